"""``xmorph teleop``: live sim2sim — G1 frame stream → causal retargeter → student tracker in MuJoCo (docs/streaming.md)."""

from __future__ import annotations

import logging
import math

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.errors import XMorphError

UNITS = {"joint_mae": "deg", "root_vel_rmse": "m/s", "yaw_rate_rmse": "rad/s", "base_height_std": "cm",
         "foot_slip": "cm/s"}


def _fmt(v, digits=3) -> str:
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}f}"


def latency_table(result: dict) -> Table:
    """Per-stage latency in the layout of the paper's Table 15 (+ p50 / p99) and the loop and reference rates."""
    from xmorph.interfaces.teleop import STAGE_NAMES, STAGES

    table = Table(title=f"live sim2sim, {result['robot']}: per-stage latency (ms; {result['latency_rows']})")
    for col in ("stage", "mean", "p50", "p99", "rows"):
        table.add_column(col, justify="right" if col != "stage" else "left")
    for k in (k for k in STAGES if k in result["latency"]):       # "restep" only with --restep
        r = result["latency"][k]
        table.add_row(STAGE_NAMES[k], _fmt(r["mean_ms"]), _fmt(r["p50_ms"]), _fmt(r["p99_ms"]), str(r["n"]))
    table.add_row("Control loop rate", f"{_fmt(result['loop_hz'], 1)} Hz", "", "",
                  f"goal {1 / result['control_dt_s']:.0f} Hz")
    table.add_row("Real-time factor", _fmt(result["realtime_factor"], 2), "", "",
                  "simulated s per wall s")
    table.add_row("Effective reference rate", f"{_fmt(result['reference_hz'], 1)} Hz", "", "",
                  f"source {result['source_fps']:.0f} Hz")
    table.add_row("Reference playback delay", f"{result['delay_ms']:.0f} ms", "", "", "")
    return table


def tracking_table(result: dict) -> Table:
    """Table 2 metrics pooled over the active segments (startup / shutdown buffers removed)."""
    from xmorph.track.evaluate import TABLE2, TABLE2_NAMES

    pooled = result["metrics"]["pooled"]
    b = result["buffers_s"]
    table = Table(title=f"tracking over the active segments ({pooled.get('clips', 0)} segment(s), "
                        f"{pooled.get('frames', 0)} frames; buffers {b['startup']:g} s start, {b['shutdown']:g} s end)")
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for k in TABLE2:
        table.add_row(TABLE2_NAMES[k], _fmt(pooled.get(k), 3), UNITS[k])
    table.add_row("Falls", str(len(result["falls"])), ", ".join(sorted({t for f in result["falls"] for t in f["terms"]})))
    return table


def restep_settings(value: str | None):
    """``--restep [DIR]``: None (off), the default :class:`~xmorph.correct.restep.RestepConfig` (bare flag), or the
    settings a pipeline's ``correct`` stage folder DIR re-stepped its references with."""
    from xmorph.correct.restep import RestepConfig

    if value is None:
        return None
    if value == "":
        return RestepConfig(enabled=True)
    from xmorph.pipeline.stages import recorded_restep

    cfg = recorded_restep(value)
    if not cfg.enabled:
        raise XMorphError(f"--restep {value}: that correct stage did not re-step its references (restep.enabled is "
                          "false) — give a run whose recipe re-steps, or --restep alone for the default settings")
    return cfg


def cmd_teleop(args) -> int:
    from xmorph.interfaces import CausalRetargeter
    from xmorph.interfaces.teleop import Source, TeleopConfig, load_student_policy, parse_stalls, teleop, write_video

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s", force=True)
    for name in ("absl", "OpenGL"):
        logging.getLogger(name).setLevel(logging.WARNING)
    policy = load_student_policy(args.student, torchscript=args.torchscript)
    if policy.cfg.robot != args.robot:
        raise XMorphError(f"--student {args.student} tracks {policy.cfg.robot}, not --robot {args.robot}")
    retargeter = CausalRetargeter.from_run(args.causal)
    target = retargeter.meta.get("target_robot")
    if target and target != args.robot:
        raise XMorphError(f"--causal {args.causal} retargets to {target}, not --robot {args.robot}")
    cfg = TeleopConfig(delay_s=args.delay, hold_s=args.hold, blend_s=args.blend, stop_after_s=args.stop_after,
                       first_frame_s=args.first_timeout, duration_s=args.duration, skip_start_s=args.skip_start,
                       skip_end_s=args.skip_end,
                       ignore_terminations=tuple(args.ignore_termination or TeleopConfig.ignore_terminations),
                       restep=restep_settings(args.restep))
    source = Source(args.source, parse_stalls(args.stall), encoding=args.encoding)
    status = logging.getLogger("xmorph.teleop")
    every = max(1, int(round(10.0 / policy.layout["control_dt"])))

    def progress(tick: int, elapsed: float, mode: str) -> None:      # a status line every 10 s
        if tick and tick % every == 0:
            status.info("t=%.1f s: %d steps (%.1f Hz), stream %s", elapsed, tick, tick / elapsed, mode)

    result = teleop(retargeter, policy, source, cfg, viewer=args.viewer, progress=progress)
    if args.video:
        result["video"] = write_video(result, args.video, progress=not args.json)
    executed, reference = result.pop("clips")
    if args.save:
        from pathlib import Path

        out = Path(args.save)
        result["saved"] = {"executed": str(executed.save(out / "executed.npz")),
                           "reference": str(reference.save(out / "reference.npz"))}
    result |= {"source": args.source, "causal": str(args.causal), "student": str(args.student),
               "policy_file": "student.pt (TorchScript)" if args.torchscript else "in-library StudentNet"}
    emit(result, args.json)
    if not args.json:
        console.print(latency_table(result))
        console.print(tracking_table(result))
        for e in result["events"]:
            console.print(f"  t={e['t_s']:7.2f} s  {e['event']:8s} {e['message']}", highlight=False)
        if "video" in result:
            console.print(f"video: {result['video']['out']}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("teleop", help="live sim2sim: G1 stream → causal retargeter → student tracker in MuJoCo, real time")
    p.add_argument("--robot", required=True, help="robot the student and the causal retargeter are for (e.g. go2)")
    p.add_argument("--source", required=True,
                   help="zmq://HOST:PORT (a G1 frame publisher, topic g1) or replay:CLIP.npz (a G1 clip replayed over ZMQ)")
    p.add_argument("--causal", required=True, help="causal retargeter run (xmorph train causal)")
    p.add_argument("--student", required=True, help="student tracker run (xmorph train tracker --stage student)")
    p.add_argument("--torchscript", action="store_true", help="act with the run's exported student.pt")
    p.add_argument("--duration", type=float, help="stop after this many seconds (default: when the source stops)")
    p.add_argument("--stall", action="append", metavar="AT:FOR",
                   help="replay only: pause the replay at AT s of the clip for FOR s ('stop': disconnect); repeatable")
    p.add_argument("--delay", type=float, help="reference playback delay, s (default 1/source fps + 3 control steps + 10 ms)")
    p.add_argument("--hold", type=float, default=0.5, help="hold the last reference this long when the stream stalls (s)")
    p.add_argument("--blend", type=float, default=1.0, help="blend to the standing reference (and back) over this long (s)")
    p.add_argument("--stop-after", type=float, default=10.0,
                   help="end the run after this long without a frame (s; a replay ends hold + blend + 1 s after its clip)")
    p.add_argument("--first-timeout", type=float, default=10.0, help="give up if no frame arrives within this long (s)")
    p.add_argument("--skip-start", type=float, default=2.0, help="startup buffer of each active segment (s)")
    p.add_argument("--skip-end", type=float, default=1.0, help="shutdown buffer of each active segment (s)")
    p.add_argument("--ignore-termination", action="append", default=None, metavar="TERM",
                   help="termination terms that are no fall (default: root_drift)")
    p.add_argument("--restep", nargs="?", const="", metavar="CORRECT_DIR",
                   help="re-step the streamed references causally (planted stance feet, docs/streaming.md); with a "
                        "pipeline's correct stage folder, its recipe's restep: settings")
    p.add_argument("--encoding", choices=["binary", "json"], default="binary", help="replay encoding")
    p.add_argument("--video", help="write the executed motion with the reference ghost to this .mp4/.gif")
    p.add_argument("--viewer", action="store_true", help="open a live mujoco.viewer window")
    p.add_argument("--save", metavar="DIR", help="write DIR/executed.npz and DIR/reference.npz (the reference stream "
                                                 "at the control rate: `xmorph eval tracker --refs` tracks it offline)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_teleop)
