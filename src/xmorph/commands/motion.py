"""``xmorph motion import|export|info``: robot motion files in, xmorph clips out, and a clip at a glance."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.errors import XMorphError

# Kept here (not read from the registry) so that `xmorph --help` does not import torch; a test checks they agree.
IMPORT_FORMATS = ("asap_pkl", "g1_csv", "gmr_pkl", "mjlab_npz", "xmorph_npz")
EXPORT_FORMATS = ("g1_csv", "gmr_pkl", "mjlab_npz", "xmorph_npz")


def _choices(names: tuple[str, ...], registry: str) -> tuple[str, ...]:
    """``names`` plus the formats a plugin registered (when one has imported the registry already)."""
    formats = sys.modules.get("xmorph.motion.formats")
    return tuple(sorted({*names, *getattr(formats, registry)})) if formats is not None else names


def _options(args):
    from xmorph.motion.formats import ImportOptions

    return ImportOptions(robot=args.robot, fps=args.fps, renormalise=args.renormalise,
                         clip_limits=getattr(args, "clip_limits", False), clip=args.clip)


def _out_name(path: Path, clip, several: bool) -> str:
    if not several:
        return f"{path.stem}.npz"
    return f"{path.stem}__{re.sub(r'[^A-Za-z0-9_.-]+', '_', clip.name)}.npz"


def _violations_text(rows: list[dict]) -> str:
    if not rows:
        return "none"
    worst = rows[0]
    return f"{len(rows)} (worst {worst['joint']} +{worst['max_excess_rad']:.3f} rad)"


def cmd_motion_import(args) -> int:
    from xmorph.motion.formats import import_motion
    from xmorph.motion.summary import limit_report
    from xmorph.spec import load_robot

    opts = _options(args)
    out = Path(args.out)
    planned = []  # read and validate everything first: a bad input writes nothing
    for name in args.files:
        path = Path(name)
        fmt, clips = import_motion(path, args.format, opts)
        for clip in clips:
            planned.append((path, fmt, clip, out / _out_name(path, clip, len(clips) > 1)))
    targets: dict[Path, Path] = {}
    for path, _, _, target in planned:
        if target in targets:
            raise XMorphError(f"{path}: would write {target}, as {targets[target]} does — import them into different "
                              "--out folders or rename one")
        targets[target] = path
    rows, violation_text = [], []
    for path, fmt, clip, target in planned:
        clip.save(target)
        violations = limit_report(clip, load_robot(clip.robot))
        violation_text.append(_violations_text(violations))
        rows.append({"input": str(path), "format": fmt, "clip": clip.name, "robot": clip.robot,
                     "frames": clip.num_frames, "fps": clip.fps, "duration_s": clip.duration, "output": str(target),
                     "limit_violations": len(violations), "worst_violation": violations[0] if violations else None,
                     "repairs": clip.meta.get("repairs", []), "flags": clip.meta.get("flags", [])})
    robots = sorted({r["robot"] for r in rows})
    table = Table(title=f"imported {len(rows)} {'/'.join(robots)} clip{'s' * (len(rows) != 1)} into {out}")
    for col in ("output", "from", "frames", "fps", "seconds", "limit violations", "notes"):
        table.add_column(col, justify="right" if col in ("frames", "fps", "seconds", "notes") else "left",
                         overflow="fold")
    notes = []
    for r, vtext in zip(rows, violation_text):
        items = [*r["repairs"], *r["flags"]]
        marks = ""
        if items:
            marks = f"[{len(notes) + 1}]" if len(items) == 1 else f"[{len(notes) + 1}-{len(notes) + len(items)}]"
            notes.extend(f"[{len(notes) + i + 1}] {Path(r['output']).name}: {item}" for i, item in enumerate(items))
        source = Path(r["input"]).suffix if Path(r["input"]).stem == Path(r["output"]).stem else Path(r["input"]).name
        table.add_row(Path(r["output"]).name, f"{source} ({r['format']})", str(r["frames"]),
                      f"{r['fps']:g}", f"{r['duration_s']:.2f}", vtext, marks or "—")
    emit({"out": str(out), "clips": rows}, args.json, table)
    if not args.json:
        for line in notes:
            console.print(line, highlight=False)
        if any(r["limit_violations"] for r in rows):
            console.print("joint-limit violations are kept (pass --clip-limits to clamp them); "
                          "`xmorph motion info CLIP` lists them", highlight=False)
    return 0


def cmd_motion_export(args) -> int:
    from xmorph.motion.formats import export_motion, import_motion

    path = Path(args.clip_file)
    _, clips = import_motion(path, args.format, _options(args))
    if len(clips) > 1:
        raise XMorphError(f"{path}: holds {len(clips)} clips — pick one with --clip ({[c.name for c in clips]})")
    written = export_motion(clips[0], args.out, args.to)
    console.print(f"wrote {written} ({args.to}, {clips[0].num_frames} frames at {clips[0].fps:g} fps)")
    return 0


def _info_table(s: dict, fmt: str) -> Table:
    table = Table(title=f"{s['name']} ({fmt}, {s['robot']})", show_header=False)
    table.add_column("key")
    table.add_column("value", overflow="fold")
    sp, h = s["root_speed_xy_mps"], s["root_height_m"]
    table.add_row("frames", str(s["frames"]))
    table.add_row("fps", f"{s['fps']:g}")
    table.add_row("duration", f"{s['duration_s']:.2f} s")
    table.add_row("root path length (xy)", f"{s['root_path_length_xy_m']:.2f} m")
    table.add_row("root speed (xy) mean / p95 / max", f"{sp['mean']:.3f} / {sp['p95']:.3f} / {sp['max']:.3f} m/s")
    table.add_row("root height min / max", f"{h['min']:.3f} / {h['max']:.3f} m")
    table.add_row("yaw rate p95", f"{s['yaw_rate_p95_radps']:.3f} rad/s")
    if s["limit_violations"]:
        table.add_row("joint-limit violations", "\n".join(
            f"{v['joint']}: +{v['max_excess_rad']:.4f} rad, {v['fraction_of_frames']:.1%} of frames"
            for v in s["limit_violations"]))
    else:
        table.add_row("joint-limit violations", "none")
    for key in ("filled_joints", "repairs", "flags"):
        if s[key]:
            table.add_row(key.replace("_", " "), "\n".join(s[key]))
    return table


def cmd_motion_info(args) -> int:
    from xmorph.motion.formats import import_motion
    from xmorph.motion.summary import summarize
    from xmorph.spec import load_robot

    path = Path(args.file)
    fmt, clips = import_motion(path, args.format, _options(args))
    summaries = []
    for clip in clips:
        s = summarize(clip, load_robot(args.robot or clip.robot))
        s["format"] = fmt
        summaries.append(s)
    if args.json:
        emit(summaries[0] if len(summaries) == 1 else {"file": str(path), "format": fmt, "clips": summaries}, True)
    else:
        for s in summaries:
            console.print(_info_table(s, fmt))
    return 0


def _import_flags(p, robot_help: str) -> None:
    p.add_argument("--format", choices=_choices(IMPORT_FORMATS, "IMPORTERS"),
                   help="input format (default: detected from extension/content)")
    p.add_argument("--robot", help=robot_help)
    p.add_argument("--fps", type=float, help="frame rate (frames/s): needed for CSV other than 30 FPS; overrides the file")
    p.add_argument("--renormalise", action="store_true", help="normalise non-unit root quaternions (recorded as a repair)")
    p.add_argument("--clip", help="in a file holding several clips (ASAP), only this one")


def register(sub) -> None:
    from xmorph.commands.library import add_synth_command

    motion = sub.add_parser("motion", help="import, export, inspect and synthesize robot motion").add_subparsers(
        dest="motion_command", required=True)
    add_synth_command(motion)
    robot_help = "robot the motion is for, when the file does not say (default g1)"
    p = motion.add_parser("import", help="convert motion files (G1 CSV, GMR/ASAP pickle, mjlab npz) to xmorph clips")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--out", required=True, help="output folder for the .npz clips (named after the inputs)")
    _import_flags(p, robot_help)
    p.add_argument("--clip-limits", action="store_true",
                   help="clamp joint angles into the robot's limits (recorded as a repair); default: keep and report")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_motion_import)
    p = motion.add_parser("export", help="write a clip as G1 CSV, GMR pickle, mjlab npz or xmorph npz")
    p.add_argument("clip_file", metavar="CLIP", help="an xmorph .npz clip (or any importable motion file)")
    p.add_argument("--to", required=True, choices=_choices(EXPORT_FORMATS, "EXPORTERS"))
    p.add_argument("--out", required=True, help="output file")
    _import_flags(p, robot_help)
    p.set_defaults(func=cmd_motion_export)
    p = motion.add_parser("info", help="frames, fps, root speed and height, yaw rate, joint-limit violations, repairs")
    p.add_argument("file", metavar="FILE", help="any importable motion file")
    _import_flags(p, robot_help)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_motion_info)
