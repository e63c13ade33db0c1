"""gesto's composing layer: the pipeline and its document, the HTTP service, the command
line and the paper's experiment (docs/architecture.md). Nothing of robots, planning or
generative imports it."""
