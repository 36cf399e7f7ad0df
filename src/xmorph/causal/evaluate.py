"""Streamed quality of a causal retargeter: its output against the offline corrected references.

Each G1 source clip is streamed frame by frame through :class:`~xmorph.interfaces.runtime.CausalRetargeter`
(``clip_frames`` → ``reset()`` → ``step(frame)``: the real runtime path, online features and root
integration included) and compared with the offline reference of the same name:

* joint MAE (deg): mean |q_out − q_ref| over joints and frames;
* root velocity RMSE (m/s): horizontal root velocity in each trajectory's own heading frame,
  v_t = R_z(ψ_t)ᵀ (p_{t+1} − p_t) · fps (x, y), RMSE of the 2-vector error over frames;
* yaw-rate RMSE (rad/s) and root height RMSE (cm);
* the feet: paper Table 1's foot slip, contact share, near-ground share, penetration p95 and floating error of
  the streamed clips and of the references, pooled frame by frame. A root height that is wrong per clip shows
  here as feet inside the floor or floating above it while the joint MAE stays small.

With ``restep`` (a :class:`~xmorph.correct.restep.RestepConfig`) the stream is re-stepped causally after the
runtime (:class:`~xmorph.causal.restep.StreamRestepper`), as ``xmorph teleop --restep`` does.

Velocities come from the root *trajectories* (the streamed output's integrated root, the reference's root),
so the figures are what a consumer of the stream sees. Errors are kept as per-frame sums (:func:`errors`) so
that clips and time windows pool by frame count (:func:`pool`, :func:`summarise`).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from xmorph.errors import XMorphError

FEET_KEYS = ("foot_slip", "contact_fraction", "near_ground_fraction", "penetration_p95", "floating_err")
ERROR_SUMS = ("frames", "q_abs", "v_sq", "w_sq", "z_sq")


def local_motion(pos: np.ndarray, yaw: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """([T, 2] horizontal velocity in the heading frame (m/s), [T] yaw rate (rad/s)) of a root trajectory
    ``pos`` [T, 3] (m), ``yaw`` [T] (rad); the last frame repeats the one before."""
    dp = (pos[1:, :2] - pos[:-1, :2]) * fps
    c, s = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    v = np.stack([c * dp[:, 0] + s * dp[:, 1], -s * dp[:, 0] + c * dp[:, 1]], -1)
    w = ((yaw[1:] - yaw[:-1] + np.pi) % (2 * np.pi) - np.pi) * fps
    return np.concatenate([v, v[-1:]]), np.concatenate([w, w[-1:]])


def stream_clip(rt, clip, restep=None):
    """Stream the G1 ``clip`` through the runtime ``rt`` (then a fresh causal re-stepper when ``restep`` is a
    :class:`~xmorph.correct.restep.RestepConfig`): (the output as a :class:`MotionClip` of the runtime's robot at
    the source fps, mean seconds per frame). Raises if the runtime drops a frame."""
    from xmorph.interfaces.runtime import clip_frames
    from xmorph.motion.clip import MotionClip

    rt.reset()
    restepper = None
    if restep is not None:
        from xmorph.causal.restep import StreamRestepper
        from xmorph.spec import load_robot

        restepper = StreamRestepper(load_robot(rt.meta["target_robot"]), rt.fps, restep, rt.restart_after_s)
    q, p, quat = [], [], []
    frames = clip_frames(clip)
    t0 = time.perf_counter()
    for f in frames:
        out = rt.step(f)
        if out is None:
            raise XMorphError(f"{clip.name}: frame {f.seq} was dropped by the runtime (faults {dict(rt.faults)})")
        if restepper is not None:
            out = restepper.step(out)
        q.append(out.dof_pos)
        p.append(out.root_pos)
        x, y, z, w = out.root_rot
        quat.append((w, x, y, z))
    dt = (time.perf_counter() - t0) / max(len(frames), 1)
    streamed = MotionClip.from_arrays(np.asarray(q), np.asarray(p), np.asarray(quat), robot=rt.meta["target_robot"],
                                      joint_names=list(rt.meta["target_joints"]), fps=clip.fps, name=clip.name)
    return streamed, dt


def trajectory(clip) -> dict:
    """The arrays the errors compare (float64): joints [T, n] (rad), heading-frame velocity [T, 2], yaw rate [T],
    root height [T] (m)."""
    from xmorph.track.quat import yaw

    pos = clip.root_pos.double().numpy()
    v, w = local_motion(pos, yaw(clip.root_quat.double()).numpy(), clip.fps)
    return {"q": clip.joint_pos.double().numpy(), "v": v, "w": w, "z": pos[:, 2]}


def errors(out: dict, ref: dict, frames: slice = slice(None)) -> dict:
    """Per-frame error sums of two :func:`trajectory` dicts over ``frames`` (so windows and clips pool by count)."""
    o, r = ({k: a[frames] for k, a in d.items()} for d in (out, ref))
    return {"frames": int(len(o["q"])), "q_abs": float(np.degrees(np.abs(o["q"] - r["q"]).mean(-1)).sum()),
            "v_sq": float(((o["v"] - r["v"]) ** 2).sum()), "w_sq": float(((o["w"] - r["w"]) ** 2).sum()),
            "z_sq": float(((o["z"] - r["z"]) ** 2).sum())}


def pool(parts: list[dict]) -> dict:
    return {k: sum(p[k] for p in parts) for k in ERROR_SUMS}


def summarise(e: dict) -> dict:
    """Error sums → joint MAE (deg), root velocity RMSE (m/s), yaw-rate RMSE (rad/s), root height RMSE (cm)."""
    n = max(e["frames"], 1)
    return {"frames": e["frames"], "joint_mae_deg": e["q_abs"] / n, "root_vel_rmse": math.sqrt(e["v_sq"] / n),
            "yaw_rate_rmse": math.sqrt(e["w_sq"] / n), "root_height_rmse_cm": 100 * math.sqrt(e["z_sq"] / n)}


def feet(clips: list, spec=None) -> dict:
    """Table 1 reference metrics of ``clips`` pooled frame by frame, the :data:`FEET_KEYS` only."""
    from xmorph.metrics import reference_metrics_batch

    m = reference_metrics_batch(clips, spec)
    return {k: m[k] for k in FEET_KEYS}


def evaluate_streaming(rt, sources: list, references: list, spec=None, window_s: float | None = None,
                       restep=None, save_dir=None) -> dict:
    """Stream each source clip through ``rt`` and score it against the reference at the same index.

    ``sources``: G1 clips; ``references``: the robot's offline references, same names, frame counts and fps;
    ``spec``: the robot spec for the feet (``None``: each clip's own). Returns per clip and pooled errors
    (:func:`summarise`), the feet of the streamed clips and of the references, the mean runtime step (ms), the
    runtime's faults and, with ``window_s``, the errors over consecutive windows of the longest clip (drift).
    ``restep``: re-step the stream causally with these settings (:func:`stream_clip`); ``save_dir``: also write
    each streamed clip there as ``NAME.npz`` (e.g. for ``xmorph eval tracker --refs``).
    """
    clips, sums, streamed, step_s, paths = {}, [], [], [], {}
    for src, ref in zip(sources, references, strict=True):
        if ref.num_frames != src.num_frames or ref.fps != src.fps:
            raise XMorphError(f"{ref.name}: the reference has {ref.num_frames} frames at {ref.fps} fps, the source "
                              f"{src.num_frames} at {src.fps} — pair each source with the reference made from it")
        if list(ref.joint_names) != list(rt.meta["target_joints"]):
            raise XMorphError(f"{ref.name}: reference joints {list(ref.joint_names)} differ from the causal run's "
                              f"target joints {list(rt.meta['target_joints'])} — use references of the run's robot")
        out, dt = stream_clip(rt, src, restep)
        if save_dir is not None:
            out.name = ref.name
            out.save(Path(save_dir) / f"{ref.name}.npz")
        out_path, ref_path = trajectory(out), trajectory(ref)
        paths[ref.name] = (out_path, ref_path, ref.fps)
        e = errors(out_path, ref_path)
        sums.append(e)
        clips[ref.name] = summarise(e)
        streamed.append(out)
        step_s.append(dt)
    report = {"clips": clips, "pooled": summarise(pool(sums)),
              "feet": {"streamed": feet(streamed, spec), "reference": feet(references, spec)},
              "runtime_step_ms_mean": 1e3 * float(np.mean(step_s)), "faults": dict(rt.faults)}
    if window_s:
        longest = max(clips, key=lambda n: clips[n]["frames"])
        out, ref, fps = paths[longest]
        win, n = max(1, int(round(window_s * fps))), clips[longest]["frames"]
        report["drift"] = {"clip": longest, "window_s": window_s, "windows": [
            {"start_s": a / fps, "end_s": min(a + win, n) / fps, **summarise(errors(out, ref, slice(a, a + win)))}
            for a in range(0, n, win)]}
    return report


__all__ = ["FEET_KEYS", "errors", "evaluate_streaming", "feet", "local_motion", "pool", "stream_clip", "summarise",
           "trajectory"]
