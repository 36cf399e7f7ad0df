"""``xmorph skill "TEXT"``: text → the best-matching G1 motion → retargeted and corrected robot reference."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

from xmorph.commands.output import emit
from xmorph.errors import XMorphError


def cmd_skill(args) -> int:
    from xmorph.interfaces.skill import text_to_reference

    run = Path(args.run or Path("runs") / f"{args.recipe}-{args.profile or 'default'}")
    if not (run / "report.json").is_file():
        raise XMorphError(f"{run} is no pipeline run (no report.json) — run `xmorph run {args.recipe} "
                          f"--profile {args.profile or 'quick'}` first, or pass --run DIR")
    result = text_to_reference(args.text, run)
    out = Path(args.out)
    for key in ("source", "raw", "corrected", "tracked"):
        if key in result:
            result[key].save(out / f"{key}.npz")
    payload = {"text": args.text, **result["choice"], "out": str(out)}
    if "tracking" in result:
        payload["tracking"] = result["tracking"]
        payload["tracked"] = (f"{result['tracked'].duration:.2f} s of {result['corrected'].duration:.2f} s, "
                              f"fell: {bool(result['tracking'].get('falls'))}")
    if args.video:
        from xmorph.viz.video import render_clips

        video = render_clips([result["source"], result["raw"], result["corrected"]], out / "skill.mp4",
                             progress=not args.json, width=320, height=240)
        payload["video"] = str(video.out)
        if "tracked" in result:  # the robot in MuJoCo with the corrected reference as a ghost
            tracked = render_clips([result["tracked"], result["corrected"].slice(0, result["tracked"].num_frames)],
                                   out / "tracked.mp4", layout="overlay", progress=not args.json, width=480,
                                   height=360)
            payload["tracked_video"] = str(tracked.out)
    table = Table("key", "value", title=f"skill: {args.text!r}")
    for k in ("chosen", "score", "file", "out", "tracked", "video", "tracked_video"):
        if k in payload:
            table.add_row(k, str(payload[k]))
    emit(payload, args.json, table)
    return 0


def register(sub) -> None:
    p = sub.add_parser("skill", help="text → retrieved G1 motion → retargeted, corrected reference, tracked in MuJoCo")
    p.add_argument("text")
    p.add_argument("--recipe", default="go2_locomotion", help="recipe whose run to use (default go2_locomotion)")
    p.add_argument("--profile", help="profile of that run (its folder is runs/<recipe>-<profile>)")
    p.add_argument("--run", help="a pipeline run folder (overrides --recipe/--profile)")
    p.add_argument("--out", default="out/skill")
    p.add_argument("--video", action="store_true",
                   help="render source | raw | corrected to OUT/skill.mp4 (and the tracked robot to OUT/tracked.mp4)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_skill)
