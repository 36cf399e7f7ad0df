"""Accuracy of the causal streaming retargeter against the offline stack's corrected references.

    .venv/bin/python benchmarks/causal_accuracy.py --run RUN --source DIR --reference DIR \
        [--baseline DIR] [--batched] [--window-s 30] [--threads 1] [--json]

Each G1 clip in ``--source`` is streamed frame by frame through
:class:`~xmorph.interfaces.runtime.CausalRetargeter` (``clip_frames`` → ``reset()`` → ``step(frame)``:
the real runtime path, online features and root integration included) and the output is compared with
the clip of the same name in ``--reference`` (the offline corrected Go2 reference):

* joint MAE (deg): mean |q_out − q_ref| over joints and frames;
* root velocity RMSE (m/s): horizontal root velocity in each trajectory's own local heading frame,
  v_t = R_z(ψ_t)ᵀ (p_{t+1} − p_t) · fps (x, y), RMSE of the 2-vector error over frames;
* yaw-rate RMSE (rad/s), for context;
* root height RMSE (cm) and the feet (paper Table 1's reference metrics of the streamed clip and of the
  reference, pooled over the clips): the share of foot-frames within the near-ground gate, penetration p95
  and floating error. A root height that is right on average but wrong per clip shows here as feet inside
  the floor (near-ground share up, penetration up) or floating, while the joint MAE stays small.

Velocities are taken from the root *trajectories* (the streamed output's integrated root and the
reference's root), so the metric sees what a consumer of the stream sees. Per clip and pooled (frame
weighted). The drift curve repeats the errors in consecutive ``--window-s`` windows over the longest
clip (the integrated root can drift; the joints should not). ``--baseline DIR`` adds the same errors for
clips in DIR (e.g. the raw, uncorrected offline retargets) as a context row — not streamed. ``--batched``
also scores the trainer's batched rollout (``trainer.evaluate``) on the same clips: a check that the
streaming path and the training-time evaluation agree.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np


def _yaw_wxyz(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def local_motion(pos: np.ndarray, yaw: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """([T, 2] horizontal velocity in the heading frame, [T] yaw rate); the last frame repeats the one before."""
    dp = (pos[1:, :2] - pos[:-1, :2]) * fps
    c, s = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    v = np.stack([c * dp[:, 0] + s * dp[:, 1], -s * dp[:, 0] + c * dp[:, 1]], -1)
    w = _wrap(yaw[1:] - yaw[:-1]) * fps
    return np.concatenate([v, v[-1:]]), np.concatenate([w, w[-1:]])


def stream_clip(rt, clip) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Stream ``clip`` through the runtime: (joints [T, n], root pos [T, 3], yaw [T], mean step time in s)."""
    from xmorph.interfaces.runtime import clip_frames

    rt.reset()
    q, p, yaw = [], [], []
    frames = clip_frames(clip)
    t0 = time.perf_counter()
    for f in frames:
        out = rt.step(f)
        if out is None:
            raise RuntimeError(f"{clip.name}: frame {f.seq} was dropped by the runtime (faults {dict(rt.faults)})")
        q.append(out.dof_pos)
        p.append(out.root_pos)
        x, y, z, w = out.root_rot
        yaw.append(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    dt = (time.perf_counter() - t0) / max(len(frames), 1)
    return np.asarray(q), np.asarray(p), np.asarray(yaw), dt


def errors(q, v, w, q_ref, v_ref, w_ref, z=None, z_ref=None) -> dict:
    """Per-frame error sums (so windows and clips pool by frame count); ``z``/``z_ref`` [T] root heights (m)."""
    z_sq = 0.0 if z is None else float(((z - z_ref) ** 2).sum())
    return {"frames": int(len(q)), "q_abs": float(np.degrees(np.abs(q - q_ref).mean(-1)).sum()),
            "v_sq": float(((v - v_ref) ** 2).sum(-1).sum()), "w_sq": float(((w - w_ref) ** 2).sum()), "z_sq": z_sq}


def summarise(e: dict) -> dict:
    n = max(e["frames"], 1)
    return {"frames": e["frames"], "joint_mae_deg": e["q_abs"] / n, "root_vel_rmse": math.sqrt(e["v_sq"] / n),
            "yaw_rate_rmse": math.sqrt(e["w_sq"] / n), "root_height_rmse_cm": 100 * math.sqrt(e["z_sq"] / n)}


def pool(parts: list[dict]) -> dict:
    return {k: sum(p[k] for p in parts) for k in ("frames", "q_abs", "v_sq", "w_sq", "z_sq")}


def streamed_clip(q: np.ndarray, p: np.ndarray, yaw: np.ndarray, like):
    """The streamed output as a :class:`MotionClip` of ``like``'s robot, joints and fps (root: yaw only)."""
    from xmorph.motion.clip import MotionClip

    quat = np.stack([np.cos(yaw / 2), np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2)], -1)
    return MotionClip.from_arrays(q, p, quat, robot=like.robot, joint_names=list(like.joint_names), fps=like.fps,
                                  name=like.name)


FEET_KEYS = ("near_ground_fraction", "penetration_p95", "floating_err")


def feet(clips: list) -> dict:
    """Table 1 reference metrics of ``clips`` pooled frame by frame, the FEET_KEYS only."""
    from xmorph.metrics import reference_metrics_batch

    m = reference_metrics_batch(clips)
    return {k: m[k] for k in FEET_KEYS}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True, help="causal run directory (checkpoint.pt) or checkpoint file")
    ap.add_argument("--source", required=True, help="held-out G1 source clips (.npz)")
    ap.add_argument("--reference", required=True, help="offline corrected references, same names")
    ap.add_argument("--baseline", help="optional clips (same names) scored against the references as a context row")
    ap.add_argument("--window-s", type=float, default=30.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--batched", action="store_true",
                    help="also score the trainer's batched whole-clip rollout (trainer.evaluate) as a consistency check")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    import torch

    from xmorph.interfaces.runtime import CausalRetargeter
    from xmorph.motion.clip import MotionClip

    torch.set_num_threads(args.threads)
    rt = CausalRetargeter.from_run(args.run)
    names = sorted(p.stem for p in Path(args.source).glob("*.npz") if (Path(args.reference) / p.name).exists())
    if not names:
        raise SystemExit(f"no clip name in both {args.source} and {args.reference}")
    clips, per_frame, step_s, streamed, references = {}, {}, [], [], []
    for name in names:
        src = MotionClip.load(Path(args.source) / f"{name}.npz")
        ref = MotionClip.load(Path(args.reference) / f"{name}.npz")
        if ref.num_frames != src.num_frames:
            raise SystemExit(f"{name}: {src.num_frames} source frames vs {ref.num_frames} reference frames")
        if list(ref.joint_names) != list(rt.meta["target_joints"]):
            raise SystemExit(f"{name}: reference joints differ from the run's target joints")
        q, p, yaw, dt = stream_clip(rt, src)
        step_s.append(dt)
        fps = ref.fps
        v, w = local_motion(p, yaw, fps)
        q_ref = ref.joint_pos.double().numpy()
        v_ref, w_ref = local_motion(ref.root_pos.double().numpy(), _yaw_wxyz(ref.root_quat.double().numpy()), fps)
        z, z_ref = p[:, 2], ref.root_pos[:, 2].double().numpy()
        per_frame[name] = (q, v, w, z, q_ref, v_ref, w_ref, z_ref, fps)
        clips[name] = errors(q, v, w, q_ref, v_ref, w_ref, z, z_ref)
        streamed.append(streamed_clip(q, p, np.asarray(yaw), ref))
        references.append(ref)
        if args.baseline and (Path(args.baseline) / f"{name}.npz").exists():
            b = MotionClip.load(Path(args.baseline) / f"{name}.npz")
            vb, wb = local_motion(b.root_pos.double().numpy(), _yaw_wxyz(b.root_quat.double().numpy()), fps)
            clips[name]["baseline"] = summarise(errors(b.joint_pos.double().numpy(), vb, wb, q_ref, v_ref, w_ref,
                                                       b.root_pos[:, 2].double().numpy(), z_ref))

    longest = max(names, key=lambda n: clips[n]["frames"])
    q, v, w, z, q_ref, v_ref, w_ref, z_ref, fps = per_frame[longest]
    win = max(1, int(round(args.window_s * fps)))
    drift = []
    for a in range(0, len(q), win):
        b = min(a + win, len(q))
        drift.append({"start_s": a / fps, "end_s": b / fps,
                      **summarise(errors(q[a:b], v[a:b], w[a:b], q_ref[a:b], v_ref[a:b], w_ref[a:b], z[a:b], z_ref[a:b]))})

    report = {"run": str(args.run), "source": args.source, "reference": args.reference,
              "clips": {n: {**summarise(clips[n]), **({"baseline": clips[n]["baseline"]} if "baseline" in clips[n] else {})}
                        for n in names},
              "pooled": summarise(pool([clips[n] for n in names])),
              "drift": {"clip": longest, "window_s": args.window_s, "windows": drift},
              "feet": {"streamed": feet(streamed), "reference": feet(references)},
              "runtime_step_ms_mean": 1e3 * float(np.mean(step_s)), "threads": args.threads,
              "faults": dict(rt.faults)}
    base = [n for n in names if "baseline" in clips[n]]
    if base:
        bs = [clips[n]["baseline"] for n in base]
        report["pooled_baseline"] = summarise({"frames": sum(b["frames"] for b in bs),
                                               "q_abs": sum(b["joint_mae_deg"] * b["frames"] for b in bs),
                                               "v_sq": sum(b["root_vel_rmse"] ** 2 * b["frames"] for b in bs),
                                               "w_sq": sum(b["yaw_rate_rmse"] ** 2 * b["frames"] for b in bs),
                                               "z_sq": sum((b["root_height_rmse_cm"] / 100) ** 2 * b["frames"] for b in bs)})
    if args.batched:
        from xmorph.causal.data import Pair
        from xmorph.causal.trainer import evaluate, load_student, prepare

        student, meta, src_stats, tgt_stats, _ = load_student(args.run)
        pairs = [Pair(n, MotionClip.load(Path(args.source) / f"{n}.npz"), MotionClip.load(Path(args.reference) / f"{n}.npz"))
                 for n in names]
        data = prepare(pairs, src_stats, tgt_stats, bool(meta.get("target_height", False)))
        report["batched_evaluate"] = evaluate(student, data, tgt_stats, len(meta["target_joints"]))
    if args.json:
        print(json.dumps(report, indent=1))
        return 0
    print(f"causal run {args.run}: streamed through CausalRetargeter.step, "
          f"{report['runtime_step_ms_mean']:.3f} ms/frame mean ({args.threads} thread(s)); faults {report['faults'] or 'none'}")
    hdr = f"{'clip':<22}{'frames':>8}{'joint MAE °':>13}{'root vel RMSE m/s':>19}{'yaw rate RMSE rad/s':>21}"
    print(hdr + f"{'root z RMSE cm':>16}")
    rows = [(n, report["clips"][n]) for n in names] + [("POOLED", report["pooled"])]
    for n, r in rows:
        print(f"{n:<22}{r['frames']:>8}{r['joint_mae_deg']:>13.2f}{r['root_vel_rmse']:>19.3f}{r['yaw_rate_rmse']:>21.3f}"
              f"{r['root_height_rmse_cm']:>16.2f}")
    f = report["feet"]
    print(f"\nfeet (Table 1, pooled){'':<8}{'near the floor':>16}{'penetration p95 cm':>20}{'floating cm':>13}")
    for side in ("streamed", "reference"):
        r = f[side]
        print(f"{side:<30}{r['near_ground_fraction']:>16.2f}{r['penetration_p95']:>20.2f}{r['floating_err']:>13.2f}")
    if base:
        print(f"\nbaseline ({args.baseline}) vs the same references:")
        print(hdr)
        for n in base:
            r = clips[n]["baseline"]
            print(f"{n:<22}{r['frames']:>8}{r['joint_mae_deg']:>13.2f}{r['root_vel_rmse']:>19.3f}{r['yaw_rate_rmse']:>21.3f}")
        r = report["pooled_baseline"]
        print(f"{'POOLED':<22}{r['frames']:>8}{r['joint_mae_deg']:>13.2f}{r['root_vel_rmse']:>19.3f}{r['yaw_rate_rmse']:>21.3f}")
    if args.batched:
        r = report["batched_evaluate"]
        print(f"\ntrainer.evaluate (batched rollout, feature space, no joint clamp, 3-D root velocity): joint MAE "
              f"{r['joint_mae_deg']:.2f}°, root vel RMSE {r['root_vel_rmse']:.3f} m/s, yaw rate RMSE {r['yaw_rate_rmse']:.3f}")
    print(f"\ndrift over {longest} ({args.window_s:g} s windows):")
    print(f"{'window s':<14}{'frames':>8}{'joint MAE °':>13}{'root vel RMSE m/s':>19}{'yaw rate RMSE rad/s':>21}")
    for d in drift:
        print(f"{d['start_s']:>5.0f}–{d['end_s']:<8.0f}{d['frames']:>8}{d['joint_mae_deg']:>13.2f}"
              f"{d['root_vel_rmse']:>19.3f}{d['yaw_rate_rmse']:>21.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
