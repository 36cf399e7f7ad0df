"""``xmorph train causal``, ``xmorph stream replay|run`` and ``xmorph bench-causal`` (docs/streaming.md)."""

from __future__ import annotations

import logging

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.errors import XMorphError


def _overrides(items: list[str] | None) -> dict:
    import yaml

    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise XMorphError(f"--set {item!r}: expected KEY=VALUE, e.g. --set train.steps=100")
        out[key] = yaml.safe_load(value)
    return out


def cmd_train_causal(args) -> int:
    import numpy as np

    from xmorph.causal.config import CausalConfig
    from xmorph.causal.data import load_pairs, resolve_pairs
    from xmorph.causal.trainer import train_causal

    root = resolve_pairs(args.pairs, args.offline, args.corrector)
    pairs = load_pairs(root)
    limits = None
    if args.task:
        from xmorph.spec import load_task

        task = load_task(args.task)
        for p in pairs:
            p.source.check_robot(task.source, f"{root}/{p.name} (source)")
            p.target.check_robot(task.target, f"{root}/{p.name} (target)")
        limits = task.target.joint_limits
    if limits is None:
        limits = np.array([[-np.inf, np.inf]] * len(pairs[0].target.joint_names))
    cfg = CausalConfig()
    if args.recipe:
        from xmorph.spec.recipe import load_recipe

        recipe = load_recipe(args.recipe)
        cfg = CausalConfig.from_mapping(recipe.sections.get("causal", {}), str(recipe.file), "causal")
    cfg = cfg.with_overrides({**_overrides(args.set), **({"train.steps": args.steps} if args.steps else {}),
                              **({"train.seed": args.seed} if args.seed is not None else {})})

    def progress(r: dict) -> None:
        if not args.json:
            val = r.get("val")
            extra = f"  val joint MAE {val['joint_mae_deg']:.2f}°  root vel RMSE {val['root_vel_rmse']:.3f}" if val else ""
            console.print(f"step {r['step']}/{r['steps']}  loss {r['loss']:.4f}{extra}  ({r['elapsed_s']:.0f} s)")

    summary = train_causal(pairs, args.out, cfg, limits, task=args.task or "", resume=args.resume, progress=progress)
    summary["pairs"] = str(root)
    emit(summary, args.json)
    if not args.json:
        console.print(f"wrote {args.out}/checkpoint.pt ({summary['steps']} steps)")
    return 0


def cmd_stream_replay(args) -> int:
    from xmorph.interfaces.runtime import clip_frames
    from xmorph.interfaces.zmq_io import replay
    from xmorph.motion.clip import MotionClip

    clip = MotionClip.load(args.clip)
    stats = replay(clip_frames(clip), args.endpoint, args.rate, args.encoding, wait_s=args.wait, loop=args.loop,
                   duration_s=args.duration)
    emit({"clip": args.clip, "endpoint": args.endpoint, **stats.to_dict()}, args.json)
    if not args.json:
        console.print(f"published {stats.published} frames in {stats.elapsed_s:.2f} s ({stats.rate_hz:.1f} Hz)")
    return 0


def cmd_stream_run(args) -> int:
    from xmorph.interfaces.runtime import CausalRetargeter
    from xmorph.interfaces.zmq_io import run_bridge

    logging.basicConfig(level=logging.WARNING, format="%(asctime)s %(name)s %(message)s")
    rt = CausalRetargeter.from_run(args.model)
    stats = run_bridge(rt, args.source, args.output, args.encoding, max_frames=args.max_frames,
                       duration_s=args.duration, idle_timeout_s=args.idle_timeout, first_timeout_s=args.first_timeout)
    emit(stats.to_dict(), args.json)
    if not args.json:
        console.print(f"received {stats.received}, published {stats.published} references "
                      f"({stats.rate_hz:.1f} Hz); faults: {stats.faults or 'none'}")
    return 0


def cmd_bench_causal(args) -> int:
    from xmorph.causal.bench import bench_end_to_end, bench_latency

    result = {"latency": bench_latency(args.frames, threads=args.threads, compile=args.compile)}
    if not args.no_e2e:
        process = not args.threaded_e2e
        result["end_to_end_unthrottled"] = bench_end_to_end(args.e2e_frames, 0.0, args.encoding, process=process)
        result["end_to_end_30hz"] = bench_end_to_end(0, 30.0, args.encoding, duration_s=args.duration, process=process)
    lat = result["latency"]
    table = Table(title=f"causal student step, batch 1, {lat['threads']} thread(s), {lat['model']['parameters']:,} params "
                        f"(goal p50 ≤ 0.3 ms, p99 ≤ 1.0 ms; paper 1.3 ms)")
    for col in ("method", "p50 ms", "p99 ms", "p99 cpu ms", "× eager"):
        table.add_column(col, justify="right")
    for r in lat["rows"]:
        table.add_row(r["method"], f"{r['p50_ms']:.3f}", f"{r['p99_ms']:.3f}", f"{r['p99_cpu_ms']:.3f}",
                      f"{r['speedup_p50_vs_eager']:.2f}")
    emit(result, args.json, table)
    if not args.json:
        for key in ("end_to_end_unthrottled", "end_to_end_30hz"):
            if key in result:
                e = result[key]
                console.print(f"{key}: {e['frames_received']}/{e['frames_sent']} frames, lost {e['lost']}, "
                              f"bridge {e['bridge_rate_hz']} Hz")
    return 0


def add_train_causal(train_subparsers) -> None:
    p = train_subparsers.add_parser("causal", help="train the causal (real-time) retargeting student on paired clips")
    p.add_argument("--task", help="task spec (checks the pairs' robots; target joint limits)")
    p.add_argument("--offline", help="offline retargeter run (pairs looked up here if not in --corrector)")
    p.add_argument("--corrector", help="corrector run holding pairs/{source,target}/NAME.npz")
    p.add_argument("--pairs", help="pairs directory (source/ and target/ clips with the same names)")
    p.add_argument("--out", required=True, help="run directory (checkpoint.pt, config.json, metrics.jsonl)")
    p.add_argument("--recipe", help="recipe whose causal: section configures the run")
    p.add_argument("--steps", type=int, help="optimiser steps (default: 50 epochs)")
    p.add_argument("--seed", type=int)
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override, e.g. train.batch_size=64")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_train_causal)


def register(sub) -> None:
    stream = sub.add_parser("stream", help="live streaming (ZMQ): replay a clip, run the causal retargeter")
    ss = stream.add_subparsers(dest="stream_command", required=True)
    p = ss.add_parser("replay", help="publish a recorded G1 clip as a live source")
    p.add_argument("clip")
    p.add_argument("--rate", type=float, default=30.0, help="frames/s (0: as fast as possible)")
    p.add_argument("--endpoint", default="tcp://127.0.0.1:5555")
    p.add_argument("--encoding", choices=["binary", "json"], default="binary")
    p.add_argument("--wait", type=float, default=5.0, help="seconds to wait for a subscriber")
    p.add_argument("--loop", action="store_true", help="repeat the clip (with --duration)")
    p.add_argument("--duration", type=float, help="stop after this many seconds")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_stream_replay)
    p = ss.add_parser("run", help="subscribe to G1 frames, publish robot references with a trained student")
    p.add_argument("--model", required=True, help="causal run directory or checkpoint")
    p.add_argument("--source", default="tcp://127.0.0.1:5555", help="G1 frame publisher to connect to")
    p.add_argument("--output", default="tcp://127.0.0.1:5556", help="endpoint to bind for robot references")
    p.add_argument("--encoding", choices=["binary", "json"], default="binary")
    p.add_argument("--max-frames", type=int)
    p.add_argument("--duration", type=float)
    p.add_argument("--idle-timeout", type=float, default=5.0, help="stop after this long without a frame")
    p.add_argument("--first-timeout", type=float, default=30.0, help="stop if no frame arrives within this long")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_stream_run)


def add_bench_causal(bench_subparsers) -> None:
    p = bench_subparsers.add_parser("causal", help="latency of the paper-sized causal student and end-to-end ZMQ rate")
    p.add_argument("--frames", type=int, default=3000)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--compile", action="store_true", help="also try torch.compile (slow to compile)")
    p.add_argument("--no-e2e", action="store_true")
    p.add_argument("--e2e-frames", type=int, default=5000)
    p.add_argument("--duration", type=float, default=10.0, help="seconds of the 30 Hz replay")
    p.add_argument("--encoding", choices=["binary", "json"], default="binary")
    p.add_argument("--threaded-e2e", action="store_true",
                   help="run the bridge as a thread of the benchmark process (default: its own process)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench_causal)
