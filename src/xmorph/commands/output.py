"""Shared helpers of the command modules: consoles and table/JSON output."""

from __future__ import annotations

import json
from pathlib import Path

from rich.console import Console
from rich.table import Table

from xmorph.errors import XMorphError

console = Console()
errors = Console(stderr=True, soft_wrap=True)  # one unbroken paragraph per error


def emit(payload: dict, as_json: bool, table: Table | None = None) -> None:
    """Print ``payload`` as one JSON object (``--json``) or ``table`` for humans."""
    if as_json:
        print(json.dumps(payload, indent=2, default=float))
    elif table is not None:
        console.print(table)


def clip_paths(out: Path, clips: list, inputs: list[str]) -> list[Path]:
    """``out/<clip name>.npz`` for each clip. Two clips of one name would overwrite each other: an error,
    raised before anything is written."""
    paths = [out / f"{c.name or f'clip{i}'}.npz" for i, c in enumerate(clips)]
    seen: dict[Path, int] = {}
    for i, path in enumerate(paths):
        if path in seen:
            raise XMorphError(f"{' '.join(inputs)}: clips {seen[path]} and {i} are both named {clips[i].name!r} and would "
                              f"both be written to {path} — give each clip its own name (MotionClip.name) or process "
                              "them into separate --out folders")
        seen[path] = i
    return paths
