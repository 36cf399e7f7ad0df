"""Accuracy of the causal streaming retargeter against the offline stack's corrected references.

    .venv/bin/python benchmarks/causal_accuracy.py --run RUN --source DIR --reference DIR \
        [--baseline DIR] [--batched] [--window-s 30] [--threads 1] [--restep] [--save DIR] [--json]

Each G1 clip in ``--source`` is streamed frame by frame through the runtime and compared with the clip of
the same name in ``--reference`` (the offline corrected Go2 reference) by
:func:`xmorph.causal.evaluate.evaluate_streaming` (its docstring defines the figures: joint MAE, root
velocity, yaw-rate and root height errors, and Table 1's feet of the streamed clips and of the references).
The pipeline's ``evaluate_causal`` stage reports the same figures on a run's held-out clips. This script adds:
the drift curve (the errors in consecutive ``--window-s`` windows over the longest clip: the integrated root
can drift, the joints should not); ``--baseline DIR``, the same errors for clips in DIR (e.g. the raw,
uncorrected offline retargets) as a context row, not streamed; ``--batched``, the trainer's batched rollout
(``trainer.evaluate``) on the same clips, a check that the streaming path and the training-time evaluation
agree.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True, help="causal run directory (checkpoint.pt) or checkpoint file")
    ap.add_argument("--source", required=True, help="held-out G1 source clips (.npz)")
    ap.add_argument("--reference", required=True, help="offline corrected references, same names")
    ap.add_argument("--baseline", help="optional clips (same names) scored against the references as a context row")
    ap.add_argument("--window-s", type=float, default=30.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--restep", action="store_true",
                    help="re-step the stream causally (xmorph.causal.restep, default restep: settings) as teleop --restep")
    ap.add_argument("--batched", action="store_true",
                    help="also score the trainer's batched whole-clip rollout (trainer.evaluate) as a consistency check")
    ap.add_argument("--save", metavar="DIR", help="write the streamed clips to DIR (NAME.npz), e.g. for xmorph eval tracker")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    import torch

    from xmorph.causal.evaluate import errors, evaluate_streaming, pool, summarise, trajectory
    from xmorph.correct.restep import RestepConfig
    from xmorph.interfaces.runtime import CausalRetargeter
    from xmorph.motion.clip import MotionClip

    torch.set_num_threads(args.threads)
    rt = CausalRetargeter.from_run(args.run)
    names = sorted(p.stem for p in Path(args.source).glob("*.npz") if (Path(args.reference) / p.name).exists())
    if not names:
        raise SystemExit(f"no clip name in both {args.source} and {args.reference}")
    def load(folder: str, name: str) -> MotionClip:
        clip = MotionClip.load(Path(folder) / f"{name}.npz")
        clip.name = name  # rows are keyed by file name
        return clip

    references, sources = [load(args.reference, n) for n in names], [load(args.source, n) for n in names]
    report = {"run": str(args.run), "source": args.source, "reference": args.reference, "threads": args.threads,
              **evaluate_streaming(rt, sources, references, window_s=args.window_s,
                                   restep=RestepConfig(enabled=True) if args.restep else None, save_dir=args.save)}
    base = {}
    for ref in references:
        if args.baseline and (Path(args.baseline) / f"{ref.name}.npz").exists():
            base[ref.name] = errors(trajectory(load(args.baseline, ref.name)), trajectory(ref))
            report["clips"][ref.name]["baseline"] = summarise(base[ref.name])
    if base:
        report["pooled_baseline"] = summarise(pool(list(base.values())))
    if args.batched:
        from xmorph.causal.data import Pair
        from xmorph.causal.trainer import evaluate, load_student, prepare

        student, meta, src_stats, tgt_stats, _ = load_student(args.run)
        pairs = [Pair(r.name, src, r) for src, r in zip(sources, references)]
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
    print(f"\nfeet (Table 1, pooled){'':<8}{'slip cm/s':>11}{'contact':>9}{'near the floor':>16}"
          f"{'penetration p95 cm':>20}{'floating cm':>13}")
    for side, r in (("streamed, re-stepped" if args.restep else "streamed", f["streamed"]), ("reference", f["reference"])):
        print(f"{side:<30}{r['foot_slip']:>11.2f}{r['contact_fraction']:>9.2f}{r['near_ground_fraction']:>16.2f}"
              f"{r['penetration_p95']:>20.2f}{r['floating_err']:>13.2f}")
    if base:
        print(f"\nbaseline ({args.baseline}) vs the same references:")
        print(hdr)
        for n in base:
            r = report["clips"][n]["baseline"]
            print(f"{n:<22}{r['frames']:>8}{r['joint_mae_deg']:>13.2f}{r['root_vel_rmse']:>19.3f}{r['yaw_rate_rmse']:>21.3f}")
        r = report["pooled_baseline"]
        print(f"{'POOLED':<22}{r['frames']:>8}{r['joint_mae_deg']:>13.2f}{r['root_vel_rmse']:>19.3f}{r['yaw_rate_rmse']:>21.3f}")
    if args.batched:
        r = report["batched_evaluate"]
        print(f"\ntrainer.evaluate (batched rollout, feature space, no joint clamp, 3-D root velocity): joint MAE "
              f"{r['joint_mae_deg']:.2f}°, root vel RMSE {r['root_vel_rmse']:.3f} m/s, yaw rate RMSE {r['yaw_rate_rmse']:.3f}")
    print(f"\ndrift over {report['drift']['clip']} ({args.window_s:g} s windows):")
    print(f"{'window s':<14}{'frames':>8}{'joint MAE °':>13}{'root vel RMSE m/s':>19}{'yaw rate RMSE rad/s':>21}")
    for d in report["drift"]["windows"]:
        print(f"{d['start_s']:>5.0f}–{d['end_s']:<8.0f}{d['frames']:>8}{d['joint_mae_deg']:>13.2f}"
              f"{d['root_vel_rmse']:>19.3f}{d['yaw_rate_rmse']:>21.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
