"""``xmorph render`` (a clip, or source | target, to mp4/gif) and ``xmorph plot`` (a clip's curves to PNG)."""

from __future__ import annotations

from pathlib import Path

from xmorph.commands.output import console, emit, errors
from xmorph.errors import XMorphError


def _load(path: str, robot: str | None = None):
    from xmorph.motion.clip import MotionClip
    from xmorph.spec import load_robot

    if not Path(path).is_file():
        raise XMorphError(f"{path}: no such clip file")
    clip = MotionClip.load(path)
    spec = load_robot(robot or clip.robot)
    clip.check_robot(spec, source=path)
    return clip, spec


def cmd_render(args) -> int:
    from xmorph.viz.video import render_clips

    if Path(args.out).suffix.lower() not in (".mp4", ".gif"):
        raise XMorphError(f"render: --out {args.out} must end in .mp4 or .gif")
    clip, spec = _load(args.clip, args.robot)
    clips, specs = [clip], [spec]
    if args.with_clip:
        other, other_spec = _load(args.with_clip)
        if args.layout == "side":  # source on the left, target on the right
            clips, specs = [other, clip], [other_spec, spec]
        else:  # CLIP solid, --with as the ghost
            clips, specs = [clip, other], [spec, other_spec]
    result = render_clips(clips, args.out, layout=args.layout, specs=specs, width=args.width, height=args.height,
                          fps=args.fps, shadows=args.shadows, reflections=args.reflections,
                          multisample=args.multisample, contacts=not args.no_contacts, labels=not args.no_labels,
                          progress=not args.json)
    if not args.json:
        for w in result.warnings:
            errors.print(f"[yellow]warning:[/yellow] {w}", highlight=False)
        console.print(f"wrote {result.out} ({result.width}×{result.height}, {result.frames} frames at {result.fps:g} fps) "
                      f"in {result.seconds:.1f} s: {result.render_fps:.1f} frames/s rendered and encoded "
                      f"({result.seconds - result.render_seconds:.1f} s setup)")
    emit(result.as_dict(), args.json)
    return 0


def cmd_plot(args) -> int:
    from xmorph.viz.plot import plot_clip

    if Path(args.out).suffix.lower() != ".png":
        raise XMorphError(f"plot: --out {args.out} must end in .png")
    clip, spec = _load(args.clip, args.robot)
    out = plot_clip(clip, args.out, spec=spec, dpi=args.dpi)
    console.print(f"wrote {out}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("render", help="render a clip (optionally next to its source, or over a ghost) to mp4/gif",
                       description="Kinematic playback of a clip to mp4 or gif; feet in contact are drawn green. "
                                   "With --with SOURCE_CLIP the source is drawn on the left (robots may differ), "
                                   "or as a translucent ghost with --layout overlay (same robot).")
    p.add_argument("clip", help="xmorph clip (.npz)")
    p.add_argument("--with", dest="with_clip", metavar="SOURCE_CLIP", help="a second clip: side by side or ghost")
    p.add_argument("--out", required=True, help="output file, .mp4 or .gif")
    p.add_argument("--layout", choices=("side", "overlay"), default="side")
    p.add_argument("--width", type=int, default=480, help="pixels per panel (default 480)")
    p.add_argument("--height", type=int, default=360, help="pixels (default 360)")
    p.add_argument("--fps", type=float, help="video frame rate (default the clip's, at most 30)")
    p.add_argument("--shadows", action="store_true", help="cast shadows (slower: ~3× on a CPU)")
    p.add_argument("--reflections", action="store_true", help="floor reflections (slower: ~2.5× on a CPU)")
    p.add_argument("--multisample", action="store_true", help="4× multisample anti-aliasing (slower)")
    p.add_argument("--no-contacts", action="store_true", help="do not highlight feet in contact")
    p.add_argument("--no-labels", action="store_true", help="no robot/clip name in the corner")
    p.add_argument("--robot", help="robot spec for CLIP (default the clip's own robot name)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (no progress bar)")
    p.set_defaults(func=cmd_render)
    p = sub.add_parser("plot", help="joint trajectories, root velocity, yaw rate and foot heights of a clip to PNG")
    p.add_argument("clip", help="xmorph clip (.npz)")
    p.add_argument("--out", required=True, help="output .png")
    p.add_argument("--dpi", type=int, default=100)
    p.add_argument("--robot", help="robot spec (default the clip's own robot name)")
    p.set_defaults(func=cmd_plot)
