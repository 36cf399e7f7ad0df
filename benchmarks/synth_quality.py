"""Quality of the procedural motion library, per robot (see docs/motion-library.md).

    .venv/bin/python benchmarks/synth_quality.py [--robots go2 g1 yuna b2_z1] [--minutes 10] [--json]

Builds (in memory) a library of ``--minutes`` per robot, times it, and measures with the synthesizer's own stance
schedule: stance-foot slip, penetration p95, joint-limit violations, joint acceleration p95, steady-state
velocity / yaw-rate error; with ``xmorph.metrics.reference`` when present, its foot slip and penetration too;
and the open-loop MuJoCo replay of the standing and slow-walk clips (PD gains of the spec, 5 s, upright =
tilt < 30° and base height > 50 % of nominal): the fraction that stays upright.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np


def replay_upright(spec, clip, seconds: float = 5.0) -> bool:
    import mujoco

    from xmorph.sim.model import build_model, standing_qpos

    robot = build_model(spec)
    model = robot.model
    data = mujoco.MjData(model)
    data.qpos[:] = standing_qpos(spec, robot)
    q0 = clip.joint_pos.double().numpy()
    data.qpos[robot.qpos_index] = q0[0]
    mujoco.mj_forward(model, data)
    steps = int(seconds / model.opt.timestep)
    for k in range(steps):
        frame = min(int(k * model.opt.timestep * clip.fps), clip.num_frames - 1)
        data.ctrl[robot.actuator_index] = q0[frame]
        mujoco.mj_step(model, data)
    quat = data.qpos[robot.root_qpos][3:]
    w, x, y, z = quat
    up_z = 1 - 2 * (x * x + y * y)          # body z-axis · world z
    tilt = np.degrees(np.arccos(np.clip(up_z, -1, 1)))
    height = data.qpos[robot.root_qpos][2]
    return bool(tilt < 30 and height > 0.5 * spec.nominal_base_height)


def evaluate(robot: str, minutes: float, seed: int = 0, replay_clips: int = 12) -> dict:
    from xmorph.motion.synth import synthesize
    from xmorph.motion.synth.library import plan_library
    from xmorph.motion.synth.quality import measure
    from xmorph.spec import load_robot

    spec = load_robot(robot)
    entries = plan_library(spec, minutes, seed)
    start = time.perf_counter()
    results = [synthesize(spec, e["behaviour"], params=e["params"], seed=e["seed"]) for e in entries]
    wall = time.perf_counter() - start
    frames = sum(r.clip.num_frames for r in results)
    ms = [measure(r, spec) for r in results]
    row = {"robot": spec.name, "clips": len(results), "motion_min": round(frames / 30 / 60, 2),
           "gen_seconds": round(wall, 2),
           "slip_max_cm_s": max(m["slip_cm_s"] for m in ms),
           "slip_mean_cm_s": float(np.mean([m["slip_mean_cm_s"] for m in ms])),
           "penetration_p95_mm": max(m["penetration_p95_mm"] for m in ms),
           "limit_violations": sum(m["limit_violations"] for m in ms),
           "joint_acc_p95": float(np.percentile([m["joint_acc_p95"] for m in ms], 50)),
           "joint_acc_p95_worst_clip": max(m["joint_acc_p95"] for m in ms),
           "velocity_err_max": max(m["velocity_err"] for m in ms),
           "clamped_clips": sum(bool(r.clamps) for r in results)}
    try:
        from xmorph.metrics.reference import reference_metrics_batch

        ref = reference_metrics_batch([r.clip for r in results], spec)
        row["ref_foot_slip_cm_s"] = ref.get("foot_slip")
        row["ref_penetration_p95_cm"] = ref.get("penetration_p95")
    except Exception as exc:  # the metrics module belongs to another part of the project
        row["ref_metrics"] = f"unavailable ({type(exc).__name__}: {exc})"[:120]
    # open-loop replay of standing and slow-walk clips
    from xmorph.motion.synth.behaviours import default_gait
    from xmorph.motion.synth.morphology import analyse
    from xmorph.motion.synth.plan import max_speed

    morph = analyse(spec)
    g = default_gait(morph)
    slow = 0.3 * max_speed(morph, g, 0)
    rng = np.random.default_rng(seed)
    replay = []
    for k in range(replay_clips):
        if k % 2 == 0:
            res = synthesize(spec, "stand", seconds=5.5)
        else:
            res = synthesize(spec, g, seconds=5.5, params={"speed": float(slow * rng.uniform(0.5, 1.0))}, seed=k)
        replay.append(replay_upright(spec, res.clip))
    row["upright_stand"] = float(np.mean(replay[0::2]))
    row["upright_slow_walk"] = float(np.mean(replay[1::2]))
    row["upright_fraction"] = float(np.mean(replay))
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="+", default=["go2", "g1", "yuna", "b2_z1"])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rows = [evaluate(r, args.minutes, args.seed) for r in args.robots]
    if args.json:
        print(json.dumps(rows, indent=2, default=float))
        return 0
    keys = ["robot", "clips", "motion_min", "gen_seconds", "slip_max_cm_s", "penetration_p95_mm", "limit_violations",
            "joint_acc_p95", "velocity_err_max", "clamped_clips", "upright_stand", "upright_slow_walk"]
    print(" | ".join(keys))
    for r in rows:
        print(" | ".join(f"{r[k]:.3g}" if isinstance(r[k], float) else str(r[k]) for k in keys))
    for r in rows:
        extra = {k: v for k, v in r.items() if k.startswith("ref")}
        if extra:
            print(r["robot"], extra)
    return 0


if __name__ == "__main__":
    sys.exit(main())
