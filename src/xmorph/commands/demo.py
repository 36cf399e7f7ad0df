"""``xmorph demo``: the embedded default job."""

from __future__ import annotations

from pathlib import Path

from xmorph.commands.output import console


def cmd_demo(args) -> int:
    from xmorph.demo import run_demo

    return run_demo(Path(args.out), as_json=args.json, console=console)


def register(sub) -> None:
    p = sub.add_parser("demo", help="the embedded default job: check, stand-test and render every shipped spec")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_demo)
