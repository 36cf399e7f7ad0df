"""Command groups of the ``xmorph`` CLI, one module each with ``register(subparsers)``."""
