"""Shared helpers of the command modules: consoles and table/JSON output."""

from __future__ import annotations

import json

from rich.console import Console
from rich.table import Table

console = Console()
errors = Console(stderr=True, soft_wrap=True)  # one unbroken paragraph per error


def emit(payload: dict, as_json: bool, table: Table | None = None) -> None:
    """Print ``payload`` as one JSON object (``--json``) or ``table`` for humans."""
    if as_json:
        print(json.dumps(payload, indent=2, default=float))
    elif table is not None:
        console.print(table)
