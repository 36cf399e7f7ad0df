"""Recipes → stages: the one-command pipeline (``xmorph run``), stage caching and the run report."""
