"""``xmorph train retarget`` (unpaired training) and ``xmorph retarget`` (whole clips → target robot clips).

The lead wires :func:`add_train_retarget` under ``xmorph train`` and :func:`register` at the top level.
"""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

from xmorph.commands.output import clip_paths, emit
from xmorph.errors import XMorphError

CLIP_SUFFIXES = (".npz", ".csv", ".pkl")


def _files(paths: list[str]) -> list[Path]:
    files = []
    for p in map(Path, paths):
        if p.is_dir():
            files += sorted(f for f in p.rglob("*") if f.suffix in CLIP_SUFFIXES)
        elif p.exists():
            files.append(p)
        else:
            raise XMorphError(f"{p}: no such file or directory — give clip files or folders of clips")
    return files


def load_clips(paths: list[str], robot: str | None = None) -> list:
    """Clips from files/folders: xmorph ``.npz`` directly, other formats through the importers."""
    from xmorph.motion.clip import MotionClip

    clips = []
    for f in _files(paths):
        if f.suffix == ".npz":
            try:
                clips.append(MotionClip.load(f))
                continue
            except XMorphError:
                pass
        from xmorph.motion.formats import import_motion

        clips += import_motion(f, robot=robot)[1]
    return clips


def add_train_retarget(train_subparsers) -> None:
    p = train_subparsers.add_parser("retarget", help="train the offline retargeter (unpaired, both directions)")
    p.add_argument("--task", required=True, help="task spec name or YAML path, e.g. go2_locomotion")
    p.add_argument("--profile", default="quick", help="quick (CPU, ≤ 15 min) or full (paper Table 8)")
    p.add_argument("--data", nargs="+", required=True, metavar="DIR",
                   help="folders/files of clips of the source (G1) and target robots, sorted by each clip's robot")
    p.add_argument("--out", required=True, help="run directory (checkpoints, metrics)")
    p.add_argument("--recipe", help="recipe YAML whose 'retarget:' section overrides the defaults")
    p.add_argument("--resume", action="store_true", help="continue from OUT/last.pt")
    p.add_argument("--seed", type=int)
    p.add_argument("--steps", type=int, help="override train.steps")
    p.add_argument("--device", help="cpu, cuda, cuda:1 … (default: cuda if available)")
    p.add_argument("--wandb", choices=("off", "offline", "online"))
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_train_retarget)


def cmd_train_retarget(args) -> int:
    from xmorph.retarget.config import build_config
    from xmorph.retarget.train import train
    from xmorph.spec.paths import find_spec
    from xmorph.spec.recipe import resolved_mapping
    from xmorph.spec.task import load_task

    task = load_task(args.task)
    section, file = {}, "<defaults>"
    if args.recipe:  # its extends chain merged and its plugins imported (user loss terms)
        path = find_spec("recipes", args.recipe)
        file = str(path)
        section = resolved_mapping(path).get("retarget") or {}
    overrides = {k: v for k, v in {"train.seed": args.seed, "train.steps": args.steps, "train.device": args.device,
                                   "train.wandb": args.wandb}.items() if v is not None}
    cfg = build_config(section, task=task.name, profile=args.profile, file=file, overrides=overrides)
    clips = load_clips(args.data)
    by_robot = {r: [c for c in clips if c.robot == r] for r in (task.source.name, task.target.name)}
    for robot, group in by_robot.items():
        if not group:
            raise XMorphError(f"no {robot} clips under {' '.join(args.data)} — task {task.name} needs clips of "
                              f"{task.source.name} and {task.target.name}")
    summary = train(task, cfg, by_robot[task.source.name], by_robot[task.target.name], args.out, resume=args.resume,
                    progress=not args.json)
    table = Table("key", "value", title=f"retarget training — {task.name}")
    for k in ("steps", "best_val", "seconds", "out"):
        table.add_row(k, str(summary[k]))
    emit(summary, args.json, table)
    return 0


def register(sub) -> None:
    p = sub.add_parser("retarget", help="retarget whole clips with a trained retargeter")
    p.add_argument("--checkpoint", required=True, help="run directory or .pt file")
    p.add_argument("--in", dest="inputs", nargs="+", required=True, metavar="CLIP_OR_DIR")
    p.add_argument("--out", required=True, help="output folder of .npz clips")
    p.add_argument("--reverse", action="store_true", help="target robot → source (G1) instead")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--device", default="cpu")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_retarget)


def cmd_retarget(args) -> int:
    import time

    from xmorph.retarget.infer import load_checkpoint, retarget_clips

    net, meta = load_checkpoint(args.checkpoint, args.device)
    src, dst = ("target", "source") if args.reverse else ("source", "target")
    clips = load_clips(args.inputs, net.robot(src).name)
    if not clips:
        raise XMorphError(f"no clips found in {' '.join(args.inputs)}")
    t0 = time.perf_counter()
    results = retarget_clips(net, clips, src=src, dst=dst, batch_size=args.batch, device=args.device, fps=meta["fps"])
    seconds = time.perf_counter() - t0
    out = Path(args.out)
    rows = []
    for clip, path in zip(results, clip_paths(out, results, args.inputs)):
        clip.save(path)
        rows.append({"clip": clip.name, "frames": clip.num_frames, "file": str(path), "clamped": clip.meta["clamped"]})
    frames = sum(r["frames"] for r in rows)
    payload = {"clips": rows, "frames": frames, "seconds": seconds, "frames_per_s": frames / max(seconds, 1e-9)}
    table = Table("clip", "frames", "file", title=f"retargeted {len(rows)} clips, {payload['frames_per_s']:.0f} frames/s")
    for r in rows:
        table.add_row(r["clip"], str(r["frames"]), r["file"])
    emit(payload, args.json, table)
    return 0
