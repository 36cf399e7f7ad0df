"""The xmorph command line: robot/task specs → motion → retarget → correct → track.

Measuring commands print a table, or one JSON object with ``--json``.

Exit codes: 0 success, 1 a user error (bad spec, file or argument) reported in one paragraph.
Each command group lives in ``xmorph.commands.<group>`` and adds itself with ``register(subparsers)``.
"""

from __future__ import annotations

import argparse
import importlib
import sys

import xmorph  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
from xmorph.commands.output import errors
from xmorph.errors import SpecErrors, XMorphError

COMMAND_MODULES = ["spec", "motion", "library", "metrics", "render", "train", "retarget", "correct", "eval", "causal",
                   "run", "skill", "bench", "demo", "teleop"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="xmorph", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"xmorph {xmorph.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(f"xmorph.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from xmorph.plugins import load_env_plugins

    try:
        load_env_plugins()  # $XMORPH_PLUGINS (user terms, losses, formats): before the parsers list formats
        args = build_parser().parse_args(argv)
        return args.func(args)
    except SpecErrors as exc:
        for e in exc.errors:
            errors.print(f"error: {e}", highlight=False)
        return 1
    except XMorphError as exc:
        errors.print(f"error: {exc}", highlight=False)
        return 1


if __name__ == "__main__":
    sys.exit(main())
