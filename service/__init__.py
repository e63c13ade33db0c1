"""gesto's composing layer: the pipeline and its document, and the HTTP service over them
(docs/architecture.md). The command line and the experiment are adapters beside it; nothing
of robots, planning or generative imports it."""
