"""``xmorph eval WHAT``: the paper's ablations (Table 1 references, Table 2 trackers)."""

from __future__ import annotations

import importlib

EVALUATIONS = [("correct", "add_eval_references"), ("track", "add_eval_tracker"), ("track", "add_eval_ablation"),
               ("downstream", "add_eval_task")]


def register(sub) -> None:
    group = sub.add_parser("eval", help="evaluate references or trackers").add_subparsers(dest="eval_command",
                                                                                         required=True)
    for module, function in EVALUATIONS:
        getattr(importlib.import_module(f"xmorph.commands.{module}"), function)(group)
