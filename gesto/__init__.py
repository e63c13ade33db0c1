"""gesto: human-like, style-conditioned robot arm movements.

The project installs under this one name; its packages keep the repository's top-level
folders (``pyproject.toml`` maps them): ``gesto.robots`` (robots/), ``gesto.planning``
(planning/), ``gesto.generative`` (generative/), ``gesto.service`` (service/). The request's
path through them: docs/architecture.md.
"""
