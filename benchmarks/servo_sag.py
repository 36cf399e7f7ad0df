"""How far the servos alone leave the robot from a reference: its joints sent straight to the PD servos, no policy.

    .venv/bin/python benchmarks/servo_sag.py --recipe yuna_locomotion --clip STAND.npz [--seconds 3] [--json]

The recipe's tracking env (its ``kp``/``kd``, no randomisation, no noise, λ = 0) starts on the clip's first
frame, and every control step commands the servo targets q* = q_ref(t + 1), the clip resampled to the control
rate as the env reads it. Reported at the end: the base height below the reference (cm) and each joint's error
q − q_ref (degrees). On a standing clip this is the sag under gravity that a tracker has to make up by
offsetting its targets (docs/tracking.md, "Session 30").
"""

from __future__ import annotations

import argparse
import json


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipe", required=True, help="recipe name or path (its track: section)")
    ap.add_argument("--clip", required=True, help="a reference clip (.npz) of the recipe's robot")
    ap.add_argument("--profile", default="quick")
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    import torch
    from rich.console import Console
    from rich.table import Table
    from torchrl.envs.utils import step_mdp

    from xmorph.motion.clip import MotionClip
    from xmorph.spec import load_robot
    from xmorph.track.config import load_track_config
    from xmorph.track.evaluate import EvalProtocol, _FixedStarts, eval_config
    from xmorph.track.ppo import make_env

    torch.set_num_threads(1)
    cfg = load_track_config(args.recipe, profile=args.profile)
    spec = load_robot(cfg.robot)
    clip = MotionClip.load(args.clip)
    clip.check_robot(spec, args.clip)
    dt = spec.sim_dt * spec.decimation
    cfg = eval_config(cfg, [clip], dt, EvalProtocol(ignore_terminations=tuple(t.term for t in cfg.terminations)))
    env = make_env(cfg, [clip], 1, 0)
    base = env.base_env
    base.prior_override, base.sampler = 0.0, _FixedStarts(1)
    td = env.reset()
    steps = min(int(base.library.lengths[0]) - 1, int(round(args.seconds / dt)))   # frames at the control rate
    for _ in range(steps):
        td["action"] = (base.ref("joint_pos", 1) - base.default_pose) / base.action_scale
        td = step_mdp(env.step(td))
    err = torch.rad2deg(base.s.q[0] - base.ref("joint_pos")[0])
    result = {"recipe": str(args.recipe), "clip": str(args.clip), "seconds": steps * dt, "kp": cfg.env.kp,
              "kd": cfg.env.kd,
              "base_height_below_reference_cm": float(100 * (base.ref("root_pos")[0, 2] - base.s.root_pos[0, 2])),
              "joint_error_deg": {n: float(e) for n, e in zip(spec.joint_names, err)}}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    table = Table(title=f"{spec.name}, kp {cfg.env.kp:g} / kd {cfg.env.kd:g}, after {result['seconds']:.2f} s: base "
                        f"{result['base_height_below_reference_cm']:.2f} cm below the reference")
    table.add_column("joint")
    table.add_column("q − q_ref (deg)", justify="right")
    for name, e in result["joint_error_deg"].items():
        table.add_row(name, f"{e:+.2f}")
    Console().print(table)
    return 0


if __name__ == "__main__":
    from xmorph.errors import run_script

    run_script(main)                      # bad input (a clip, a recipe): its message, not a traceback
