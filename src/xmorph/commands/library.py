"""``xmorph library build`` and ``xmorph motion synth`` (procedural motion, :mod:`xmorph.motion.synth`)."""

from __future__ import annotations

import time
from pathlib import Path

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.errors import XMorphError


def _parse_params(items: list[str] | None) -> dict:
    params = {}
    for item in items or []:
        if "=" not in item:
            raise XMorphError(f"--param {item!r}: expected key=value, e.g. --param speed=0.8")
        k, v = item.split("=", 1)
        params[k.strip()] = v.strip()
    return params


def cmd_library_build(args) -> int:
    from tqdm import tqdm

    from xmorph.motion.synth.library import build_library
    from xmorph.spec import load_robot

    spec = load_robot(args.robot)
    start = time.perf_counter()
    bar = tqdm(total=None, unit="clip", disable=args.json, desc=f"{spec.name} library")

    def progress(done: int, total: int, label: str) -> None:
        bar.total = total
        bar.n = done
        bar.set_postfix_str(label[:40])
        bar.refresh()

    index = build_library(spec, args.minutes, args.out, seed=args.seed, fps=args.fps, progress=progress)
    bar.close()
    seconds = sum(c["seconds"] for c in index["clips"])
    payload = {"robot": spec.name, "out": str(args.out), "clips": len(index["clips"]), "motion_seconds": round(seconds, 2),
               "wall_seconds": round(time.perf_counter() - start, 2),
               "clamped": sum(bool(c["clamps"]) for c in index["clips"])}
    table = Table(title=f"{spec.name}: {payload['clips']} clips, {seconds / 60:.1f} min of motion → {args.out}")
    for col in ("category", "clips", "seconds"):
        table.add_column(col)
    cats: dict[str, list] = {}
    for c in index["clips"]:
        cats.setdefault(c["category"], []).append(c["seconds"])
    for cat, secs in sorted(cats.items()):
        table.add_row(cat, str(len(secs)), f"{sum(secs):.1f}")
    emit(payload, args.json, table)
    if not args.json:
        console.print(f"built in {payload['wall_seconds']:.1f} s; {payload['clamped']} clip(s) with reported clamps")
    return 0


def cmd_motion_synth(args) -> int:
    from xmorph.motion.synth import BEHAVIOURS, available_behaviours, synthesize
    from xmorph.spec import load_robot

    spec = load_robot(args.robot)
    if args.list or not args.behaviour:
        avail = available_behaviours(spec)
        rows = [{"behaviour": n, "available": r is None, "why_not": r or "", "description": BEHAVIOURS[n].description,
                 "params": {k: {"default": d, "help": h} for k, (d, h) in BEHAVIOURS[n].params.items()}}
                for n, r in avail.items()]
        table = Table(title=f"behaviours for {spec.name}")
        for col in ("behaviour", "ok", "parameters", "description"):
            table.add_column(col)
        for r in rows:
            table.add_row(r["behaviour"], "yes" if r["available"] else f"no: {r['why_not']}", ", ".join(r["params"]),
                          r["description"])
        emit({"robot": spec.name, "behaviours": rows}, args.json, table)
        if not args.list:
            raise XMorphError("give --behaviour NAME (one of the above) and --out CLIP.npz")
        return 0
    if not args.out:
        raise XMorphError("give --out CLIP.npz")
    res = synthesize(spec, args.behaviour, seconds=args.seconds, params=_parse_params(args.param), seed=args.seed,
                     fps=args.fps)
    res.clip.name = Path(args.out).stem      # named after its file, as `xmorph motion import` names clips
    res.clip.save(args.out)
    payload = {"out": str(args.out), "robot": spec.name, "behaviour": args.behaviour, "label": res.clip.meta["label"],
               "frames": res.clip.num_frames, "seconds": round(res.clip.duration, 3), "clamps": res.clamps,
               "ik_max_error_m": res.max_error}
    emit(payload, args.json)
    if not args.json:
        console.print(f"wrote {args.out}: {payload['label']!r}, {payload['frames']} frames")
        for c in res.clamps:
            console.print(f"[yellow]clamped:[/yellow] {c}", highlight=False)
    return 0


def add_synth_command(motion_subparsers) -> None:
    """Add ``synth`` to the ``xmorph motion`` group (called by the motion command module)."""
    p = motion_subparsers.add_parser("synth", help="synthesize a gait or behaviour clip for a robot")
    p.add_argument("--robot", required=True, help="robot name or YAML path")
    p.add_argument("--behaviour", "--behavior", dest="behaviour", help="behaviour name (see --list)")
    p.add_argument("--seconds", type=float, help="clip length (s)")
    p.add_argument("--param", action="append", metavar="KEY=VALUE", help="behaviour parameter (repeatable)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--out", help="output clip (.npz)")
    p.add_argument("--list", action="store_true", help="list the behaviours and their parameters")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_motion_synth)


def register(sub) -> None:
    lib = sub.add_parser("library", help="procedural motion libraries").add_subparsers(dest="library_command",
                                                                                        required=True)
    p = lib.add_parser("build", help="build a labelled motion library (index.json + clips); resumes if killed")
    p.add_argument("--robot", required=True)
    p.add_argument("--minutes", type=float, required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_library_build)
