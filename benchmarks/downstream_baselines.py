"""How hard is a downstream task without learning? Three fixed controllers in the task env (no training).

    .venv/bin/python benchmarks/downstream_baselines.py --recipe yuna_door [--worlds 16] [--seed 0] [--json]

* ``random``: Gaussian actions, std ``--std`` (default 0.3 = the PPO's initial exploration std on Yuna);
* ``prior``: a = 0 with the APEX action prior at λ = 1 — what the ``action`` variant executes at its start;
* ``reference``: a = (q̂_{t+1} − q0) / s, the reference's joint targets fed forward (a perfect tracker's
  command, λ = 0).

One episode per world from the reference's first frame: success rate (progress ≥ goal after the task limb
touched the object, and no fall), the share that ended early (a termination) and the mean of each world's best
progress.
Used to size the scenes (a task that random actions solve, or that the prior cannot reach, measures nothing).
"""

from __future__ import annotations

import argparse
import json

import torch

from xmorph.downstream.train import env_factory, reference_clips, variant_config
from xmorph.spec import load_robot

MODES = ("random", "prior", "reference")


def run(recipe: str, worlds: int, seed: int, std: float, profile: str | None = None) -> dict:
    cfg, task, _, _ = variant_config(recipe, profile, "none", seed)
    spec = load_robot(cfg.robot)
    env = env_factory(task, (), 0)(cfg, reference_clips(task, spec), worlds, seed).base_env
    g = torch.Generator().manual_seed(seed)
    out = {}
    for mode in MODES:
        env.prior_override = 1.0 if mode == "prior" else 0.0
        td = env.reset()
        best, ended, alive = torch.zeros(worlds), torch.zeros(worlds, dtype=torch.bool), torch.ones(worlds, dtype=torch.bool)
        success = torch.zeros(worlds, dtype=torch.bool)
        for _ in range(env.max_steps):
            if mode == "random":
                a = torch.randn(worlds, spec.num_joints, generator=g) * std
            elif mode == "prior":
                a = torch.zeros(worlds, spec.num_joints)
            else:
                a = (env.ref("joint_pos", 1) - env.default_pose) / env.action_scale
            td["action"] = a
            nxt = env.step(td)["next"]
            best = torch.maximum(best, torch.where(alive, env.task_s.progress, 0.0))
            success |= alive & env.task_s.success
            ended |= alive & nxt["terminated"].squeeze(-1)
            alive &= ~nxt["done"].squeeze(-1)
            td = nxt
        success &= ~ended                  # a fall is no success (as in the task env's evaluation)
        out[mode] = {"success_rate": float(success.float().mean()), "terminated": float(ended.float().mean()),
                     "best_progress": float(best.mean())}
    return {"recipe": recipe, "worlds": worlds, "seed": seed, "goal": task.success, "modes": out}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipe", required=True)
    ap.add_argument("--profile", default=None)
    ap.add_argument("--worlds", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--std", type=float, default=0.3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    torch.set_num_threads(1)
    res = run(args.recipe, args.worlds, args.seed, args.std, args.profile)
    if args.json:
        print(json.dumps(res, indent=2))
        return
    print(f"{res['recipe']}: {res['worlds']} worlds, goal {res['goal']}")
    print(f"{'controller':<10} {'success':>8} {'ended':>6} {'best progress':>14}")
    for mode, r in res["modes"].items():
        print(f"{mode:<10} {r['success_rate']:>8.2f} {r['terminated']:>6.2f} {r['best_progress']:>14.3f}")


if __name__ == "__main__":
    main()
