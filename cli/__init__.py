"""The ``gesto`` command line, an adapter over ``gesto.service.pipeline`` and the package's
other parts: one sub-command module per topic in ``gesto.cli.commands``."""

from gesto.cli.main import main

__all__ = ["main"]
