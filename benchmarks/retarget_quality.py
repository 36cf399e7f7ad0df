"""Quality of a trained offline retargeter on held-out source (G1) clips.

    .venv/bin/python benchmarks/retarget_quality.py --checkpoint RUN --in HELD_OUT_DIR... [--json] [--batch 16]
                                                     [--threads 1] [--smooth-s 0.25] [--save DIR] [--ee-in DIR...]

For every clip (and pooled over all frames of all clips) it prints:

- **intent**: Pearson correlation of source vs retargeted root forward velocity ``vx`` (heading frame) and
  yaw rate ``yaw``, both from the clips' root trajectories with the same finite differences
  (``xmorph.metrics.common.local_root_velocity`` / ``yaw_rate``); the ``*_s`` columns are the same after a
  centred moving average of ``--smooth-s`` seconds on both signals (intent without the per-frame jitter).
- **timing**: whether the target's gait cycles follow the source's steps. The source gait signal is the
  left-minus-right foot height (mean of each side's foot points), which oscillates once per stride. The
  target's is each foot's height minus the mean foot height. Over 4 s windows where the source moves
  (horizontal root speed > 0.3 m/s and a clear stride oscillation): ``f_ratio`` = median over windows of the
  dominant stride frequency (0.4–4 Hz) of the target feet / that of the source, ``f_ok`` = fraction of
  windows with that ratio within ±15 %, and ``lock`` = median over windows of the best |normalised
  cross-correlation| between the source signal and any target foot within a ±0.1 s lag (1 = the target
  feet move in lock-step with the source steps).
- **Table 1** reference metrics of the raw retargeter output (``reference_metrics_batch``, pooled), next to the
  paper's raw row for Go2 locomotion; per clip, ``slip`` (foot slip, cm/s) and ``float`` (floating error, cm).
- **swing**: ``xmorph.retarget.quality.swing_ratio`` — the target feet's path amplitude (heading frame, 1 s
  windows) over the source feet's, median over windows where the source steps; pooled = the frame-weighted mean.
  With the speed mapping a faithful stride is about the vmax ratio (Go2 ≈ 0.9); ≈ 0 = gliding on still legs.
- **support**: the Table-1 metrics only look at feet near the ground, so a robot hovering above it scores
  well. ``low`` = median over frames of the lowest foot's contact-surface height (cm), ``grounded`` =
  fraction of frames whose lowest foot is within ``near_ground_height`` (2.5 cm) of the ground.
- **limits**: joint-limit violations of the network output before the inference clamp (``meta['clamped']``,
  joint-frames) and of the saved clips (``MotionClip.limit_violations``).
- **end effectors** (loco-manipulation tasks only): ``xmorph.retarget.quality.ee_correlation`` of the source
  hands vs the target limbs (heading frame, per robot size, per-clip mean removed), pooled over the ``--ee-in``
  clips (default the ``--in`` clips; give G1 clips with arm raises/reaches, e.g. synthesized ``raise_limb``,
  ``reach``, ``wave_limb``, ``walk_reach``), and per clip (``per_clip``: a pooled figure can hide a limb that
  follows on some clips and moves against the hand on others).
- **throughput**: frames/s of batched inference on this CPU (``retarget_clips``, best of 3 runs after a warm-up).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import torch

PAPER_RAW = {"foot_slip": 58.76, "penetration_p95": 11.34, "contact_height_err": 6.45, "floating_err": 3.09,
             "joint_acc_p95": 32.61}
UNITS = {"foot_slip": "cm/s", "penetration_p95": "cm", "contact_height_err": "cm", "floating_err": "cm",
         "joint_acc_p95": "rad/s²", "root_speed_p95": "m/s"}


def pearson(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    den = float(np.linalg.norm(a) * np.linalg.norm(b))
    return float(a @ b / den) if den > 1e-12 else math.nan


def moving_average(x: np.ndarray, k: int) -> np.ndarray:
    if k <= 1:
        return x
    return np.convolve(np.pad(x, (k // 2, k - 1 - k // 2), mode="edge"), np.ones(k) / k, mode="valid")


def intent_signals(clip) -> tuple[np.ndarray, np.ndarray]:
    from xmorph.metrics.common import local_root_velocity, yaw_rate

    return local_root_velocity(clip)[:, 0].numpy(), yaw_rate(clip).numpy()


def foot_heights(clip, spec) -> np.ndarray:
    from xmorph.motion.fk import clip_points

    return clip_points(clip, spec, spec.feet, dtype=torch.float64)[..., 2].numpy()  # [T, K] m


def lowest_foot_height(clip, spec) -> np.ndarray:
    """Contact-surface height (m) of the lowest foot per frame [T] (the Table-1 foot model)."""
    from xmorph.metrics.common import foot_track
    from xmorph.metrics.params import ReferenceMetricParams

    return foot_track(clip, spec, ReferenceMetricParams()).height.min(dim=1).values.numpy()


def dominant_freq(x: np.ndarray, fps: float, lo: float = 0.4, hi: float = 4.0) -> tuple[float, float]:
    """(frequency of the largest spectral peak in [lo, hi] Hz, fraction of the power in that band at the peak ±1 bin)."""
    x = (x - x.mean()) * np.hanning(len(x))
    spec = np.abs(np.fft.rfft(x, n=4 * len(x))) ** 2
    f = np.fft.rfftfreq(4 * len(x), 1.0 / fps)
    band = (f >= lo) & (f <= hi)
    if not band.any() or spec[band].sum() <= 0:
        return math.nan, 0.0
    i = np.flatnonzero(band)[np.argmax(spec[band])]
    return float(f[i]), float(spec[max(i - 4, 0): i + 5].sum() / spec[band].sum())


def timing(src_clip, dst_clip, src_spec, dst_spec, window_s: float = 4.0, max_lag_s: float = 0.1) -> dict:
    fps = src_clip.fps
    hs, ht = foot_heights(src_clip, src_spec), foot_heights(dst_clip, dst_spec)
    left = [i for i, n in enumerate(src_spec.feet) if "left" in n]
    right = [i for i, n in enumerate(src_spec.feet) if "right" in n]
    s = hs[:, left].mean(1) - hs[:, right].mean(1)
    t = ht - ht.mean(1, keepdims=True)
    speed = np.linalg.norm(np.gradient(src_clip.root_pos.double().numpy()[:, :2], 1.0 / fps, axis=0), axis=1)
    L, lag = int(window_s * fps), int(max_lag_s * fps)
    ratios, locks = [], []
    for a in range(0, len(s) - L + 1, L // 2):
        w = slice(a, a + L)
        if np.median(speed[w]) < 0.3 or s[w].std() < 0.01:
            continue
        fs, peak = dominant_freq(s[w], fps)
        if not math.isfinite(fs) or peak < 0.3:  # no clear stride rhythm in the source window
            continue
        ft = [dominant_freq(t[w, k], fps) for k in range(t.shape[1])]
        ft = max(ft, key=lambda p: p[1])[0]
        ratios.append(ft / fs)
        sw = s[w] - s[w].mean()
        best = 0.0
        for k in range(t.shape[1]):
            tw = t[w, k] - t[w, k].mean()
            for d in range(-lag, lag + 1):
                x, y = (sw[d:], tw[: len(tw) - d]) if d >= 0 else (sw[: d], tw[-d:])
                c = pearson(x, y)
                if math.isfinite(c):
                    best = max(best, abs(c))
        locks.append(best)
    r = np.array(ratios)
    return {"windows": len(r), "f_ratio": float(np.median(r)) if len(r) else math.nan,
            "f_ok": float(np.mean(np.abs(r - 1) <= 0.15)) if len(r) else math.nan,
            "lock": float(np.median(locks)) if locks else math.nan}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--checkpoint", required=True, help="run directory (best.pt, else last.pt) or .pt file")
    ap.add_argument("--in", dest="inputs", nargs="+", required=True, help="held-out source clips / folders")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--smooth-s", type=float, default=0.25, help="moving-average length of the *_s columns (s)")
    ap.add_argument("--save", help="also write the retargeted clips here")
    ap.add_argument("--ee-in", nargs="+", help="source clips / folders for the end-effector correlation "
                    "(loco-manipulation tasks; default: --in)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)

    from xmorph.commands.retarget import load_clips
    from xmorph.metrics.reference import reference_metrics, reference_metrics_batch
    from xmorph.retarget.infer import load_checkpoint, retarget_clips
    from xmorph.retarget.quality import swing_ratio

    net, meta = load_checkpoint(args.checkpoint, "cpu")
    src_spec, dst_spec = net.robot("source"), net.robot("target")
    clips = load_clips(args.inputs, src_spec.name)
    out = retarget_clips(net, clips, batch_size=args.batch, fps=meta["fps"])  # warm-up + the clips measured
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        retarget_clips(net, clips, batch_size=args.batch, fps=meta["fps"])
        times.append(time.perf_counter() - t0)
    frames = sum(c.num_frames for c in clips)
    if args.save:
        for c in out:
            c.save(Path(args.save) / f"{c.name}.npz")

    rows, pooled = [], {"vx": ([], []), "yaw": ([], []), "vx_s": ([], []), "yaw_s": ([], [])}
    k = max(1, round(args.smooth_s * meta["fps"]))
    for c, r in zip(clips, out):
        (vs, ws), (vt, wt) = intent_signals(c), intent_signals(r)
        sig = {"vx": (vs, vt), "yaw": (ws, wt), "vx_s": (moving_average(vs, k), moving_average(vt, k)),
               "yaw_s": (moving_average(ws, k), moving_average(wt, k))}
        row = {"clip": c.name, "frames": c.num_frames, **{n: pearson(*p) for n, p in sig.items()}}
        for n, (a, b) in sig.items():
            pooled[n][0].append(a)
            pooled[n][1].append(b)
        row["yaw_gain"] = float(np.dot(ws - ws.mean(), wt - wt.mean()) / max(np.dot(ws - ws.mean(), ws - ws.mean()), 1e-12))
        row.update(timing(c, r, src_spec, dst_spec))
        row["swing"] = swing_ratio(c, r, src_spec, dst_spec)
        row["clamped"] = int(r.meta["clamped"])
        row["limit_violations"] = int(sum(1 for v in r.limit_violations(dst_spec).values() if v > 0))
        rows.append(row)
    pool = {"clip": "pooled", "frames": frames,
            **{n: pearson(np.concatenate(a), np.concatenate(b)) for n, (a, b) in pooled.items()}}
    for key in ("f_ratio", "f_ok", "lock"):
        vals = [r[key] for r in rows if math.isfinite(r[key])]
        pool[key] = float(np.average(vals, weights=[r["windows"] for r in rows if math.isfinite(r[key])])) if vals else math.nan
    swung = [r for r in rows if math.isfinite(r["swing"])]
    pool["swing"] = float(np.average([r["swing"] for r in swung], weights=[r["frames"] for r in swung])) if swung else math.nan
    pool["windows"] = sum(r["windows"] for r in rows)
    pool["clamped"] = sum(r["clamped"] for r in rows)
    pool["limit_violations"] = sum(r["limit_violations"] for r in rows)
    from xmorph.metrics.params import ReferenceMetricParams

    near = ReferenceMetricParams().near_ground_height  # m
    lows = []
    for row, r in zip(rows, out):
        m = reference_metrics(r, dst_spec)
        row["slip"], row["float"] = m["foot_slip"], m["floating_err"]
        low = lowest_foot_height(r, dst_spec)
        row["low"], row["grounded"] = 100 * float(np.median(low)), float(np.mean(low <= near))
        lows.append(low)
    low = np.concatenate(lows)
    pool["low"], pool["grounded"] = 100 * float(np.median(low)), float(np.mean(low <= near))
    ee = None
    if net.task.end_effectors:
        from xmorph.retarget.quality import ee_correlation

        ee_src = load_clips(args.ee_in, src_spec.name) if args.ee_in else clips
        ee_dst = retarget_clips(net, ee_src, batch_size=args.batch, fps=meta["fps"]) if args.ee_in else out
        ee = {"clips": [c.name for c in ee_src], "pairs": ee_correlation(ee_src, ee_dst, net.task),
              "per_clip": {s.name: ee_correlation([s], [t], net.task) for s, t in zip(ee_src, ee_dst)}}
    table1 = reference_metrics_batch(out, dst_spec)
    pool["slip"], pool["float"] = table1["foot_slip"], table1["floating_err"]
    result = {"checkpoint": str(args.checkpoint), "task": meta["task"], "step": meta.get("step"),
              "clips": rows, "pooled": pool, "table1_raw": table1, "paper_raw": PAPER_RAW,
              "table1_better_than_paper": {k: bool(table1[k] < v) for k, v in PAPER_RAW.items()},
              "inference": {"frames": frames, "seconds_best": min(times), "frames_per_s": frames / min(times),
                            "batch": args.batch, "threads": args.threads}, "ee_correlation": ee}
    if args.json:
        json.dump(result, sys.stdout, indent=1, default=float)
        print()
        return 0
    cols = ["clip", "frames", "vx", "yaw", "vx_s", "yaw_s", "f_ratio", "f_ok", "lock", "windows", "swing", "slip", "float",
            "low", "grounded", "clamped"]
    print(f"retarget quality — {meta['task']}, checkpoint {args.checkpoint} (step {meta.get('step')}), "
          f"*_s = {k}-frame moving average")
    print("  ".join(f"{c:>16}" if c == "clip" else f"{c:>8}" for c in cols))
    for r in rows + [pool]:
        print("  ".join(f"{r[c]:>16}" if c == "clip" else (f"{r[c]:>8d}" if isinstance(r[c], int) else f"{r[c]:>8.3f}")
                        for c in cols))
    print("\nTable 1, raw retargeter output (pooled) vs the paper's raw row:")
    for key, paper in PAPER_RAW.items():
        mark = "better" if table1[key] < paper else "WORSE"
        print(f"  {key:<20} {table1[key]:8.2f} {UNITS[key]:<7} paper {paper:7.2f}  {mark}")
    print(f"  {'root_speed_p95':<20} {table1['root_speed_p95']:8.2f} m/s")
    if ee is not None:
        print(f"\nend effectors (source vs target, heading frame / robot size, {len(ee['clips'])} clips): "
              "Pearson per axis, all axes, RMS gain")
        for pair, r in ee["pairs"].items():
            print(f"  {pair:<28} " + "  ".join(f"{k} {r[k]:6.3f}" for k in ("x", "y", "z", "xyz", "gain")))
        print("  per clip, z (up) correlation of each pair (source RMS in robot sizes; ~0: the hand is still):")
        for clip, pairs in ee["per_clip"].items():
            print(f"    {clip:<26} " + "  ".join(f"{pair} {r['z']:6.2f} ({r['source_rms']:.2f})"
                                               for pair, r in pairs.items()))
    print(f"\njoint-limit violations: {pool['limit_violations']} joints in saved clips, "
          f"{pool['clamped']} joint-frames clamped at inference")
    print(f"inference: {frames} frames in {min(times):.2f} s = {frames / min(times):.0f} frames/s "
          f"(CPU, batch {args.batch}, {args.threads} thread(s))")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
