"""CLI sub-commands, one module per topic.

Each module exposes ``register(subparsers)`` which adds its sub-commands with
``set_defaults(func=...)``; ``func(args) -> int`` is the exit status.
"""
