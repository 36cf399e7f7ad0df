"""``xmorph train STAGE``: one subcommand per trainable stage, each added by that stage's command module."""

from __future__ import annotations

import importlib

# (command module, function adding its `train` subcommand)
TRAINERS = [("retarget", "add_train_retarget"), ("correct", "add_train_correct"), ("causal", "add_train_causal"),
            ("track", "add_train_tracker"), ("downstream", "add_train_task")]


def register(sub) -> None:
    train = sub.add_parser("train", help="train a pipeline stage").add_subparsers(dest="train_command", required=True)
    for module, function in TRAINERS:
        getattr(importlib.import_module(f"xmorph.commands.{module}"), function)(train)
