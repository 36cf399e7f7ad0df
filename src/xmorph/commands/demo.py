"""``xmorph demo``: the embedded default job."""

from __future__ import annotations

from pathlib import Path

from xmorph.commands.output import console


def cmd_demo(args) -> int:
    from xmorph.demo import run_demo

    return run_demo(Path(args.out), as_json=args.json, console=console, specs_only=args.specs_only,
                    profile=args.profile)


def register(sub) -> None:
    p = sub.add_parser("demo", help="the embedded default job: spec checks, the demo pipeline and a video")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--specs-only", action="store_true", help="only check, stand-test and render the shipped specs")
    p.add_argument("--profile", default="demo", help="go2_locomotion profile: demo (≤ 20 min, quick presets) | smoke (tiny)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_demo)
