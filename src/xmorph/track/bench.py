"""``xmorph bench env``: tracking-env steps/s with random actions vs raw ``mujoco.batch`` stepping.

The raw figure steps the same compiled model (same N, threads and decimation) with
``Batch.step(nstep=decimation, stage=mjSTAGE_POS)`` and nothing else, the servo targets held at the reset
pose (``ratio``). A second raw figure writes the same kind of random targets the env gets (q0 + s·U(−1, 1))
before each step (``ratio_same_targets``): random targets make MuJoCo itself slower (more contact changes and
solver iterations), so ``ratio`` mixes the env's overhead with a heavier physics workload, while
``ratio_same_targets`` isolates the overhead. The env runs with the APEX prior at a fixed ``prior`` (λ,
default 0): at λ = 0 its servo targets are exactly q0 + s·a, the raw random loop's; at λ = 1 (where training
starts) the servos are twice as stiff and pulled towards the reference, a different physics workload
(≈ 10 % more physics time measured on Go2). Runs alternate (raw, raw random, env, …) and the best of each is
kept, so a shared, noisy machine affects all alike.

The breakdown times the parts *inside* real ``step_and_maybe_reset`` calls (exclusive times: a reference
gather made while computing a reward counts as ``references``, not ``rewards``); ``torchrl_and_rest`` is the
remainder: TorchRL's step/reset bookkeeping (spec checks, ``step_mdp``, the partial-reset merge), the
action/prior write, randomisation and the TensorDicts.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np
import torch

PARTS = {"physics": None, "state_read": "_read_state", "references": "_gather_rows", "rewards": "_rewards",
         "terminations": "_terminations", "observations": "_observations", "partial_reset_place": "_place"}


def bench_env(recipe: str, robot: str | None = None, num_envs: int = 256, steps: int = 100, repeats: int = 3,
              threads: int = 0, profile_terms: bool = True, prior: float = 0.0) -> dict:
    from xmorph.errors import XMorphError
    from xmorph.track.config import load_track_config
    from xmorph.track.env import TrackingEnv

    if not 0.0 <= prior <= 1.0:
        raise XMorphError(f"bench env --prior {prior}: the APEX prior λ runs from 1 (training starts) to 0 — "
                          "pass a value in [0, 1]")
    overrides = {"env": {"num_envs": num_envs, "threads": threads}}
    if robot:
        overrides["robot"] = robot
    cfg = load_track_config(recipe, overrides=overrides)
    env = TrackingEnv(cfg, seed=0)
    env.prior_override = float(prior)
    n, dec = env.N, env.decimation
    stage = mujoco.mjtStage.mjSTAGE_POS.value
    raw_times, rand_times, env_times = [], [], []
    action = torch.zeros(n, env.spec.num_joints)
    td = env.reset()
    gen = torch.Generator().manual_seed(0)
    q0, scale = env.default_pose.double().numpy(), env.action_scale.double().numpy()
    targets = np.random.default_rng(0)
    resets = 0
    for _ in range(repeats):
        env.reset()
        start = time.perf_counter()
        for _ in range(steps):
            env.batch.step(nstep=dec, stage=stage)
        raw_times.append(time.perf_counter() - start)
        env.reset()
        start = time.perf_counter()
        for _ in range(steps):
            env._ctrl[:, env.act_index] = q0 + scale * targets.uniform(-1, 1, (n, len(q0)))
            env.batch.step(nstep=dec, stage=stage)
        rand_times.append(time.perf_counter() - start)
        td = env.reset()
        start = time.perf_counter()
        for _ in range(steps):
            td["action"] = action.uniform_(-1, 1, generator=gen)
            nxt, td = env.step_and_maybe_reset(td)
            resets += bool(nxt["next", "done"].any())
        env_times.append(time.perf_counter() - start)
    raw = n * steps / min(raw_times)
    raw_rand = n * steps / min(rand_times)
    env_rate = n * steps / min(env_times)
    result = {"robot": env.spec.name, "num_envs": n, "decimation": dec, "threads": env.batch.nthread,
              "steps": steps, "prior": float(prior), "env_steps_per_s": env_rate, "raw_steps_per_s": raw, "ratio": env_rate / raw,
              "raw_random_targets_steps_per_s": raw_rand, "ratio_same_targets": env_rate / raw_rand,
              "physics_steps_per_s_raw": raw * dec, "torch_threads": torch.get_num_threads(),
              "env_torch_threads": cfg.env.torch_threads, "steps_with_resets": resets / (repeats * steps)}
    if profile_terms:
        result["breakdown_ms_per_step"] = _breakdown(env, steps=max(10, steps // 2))
    return result


class _Timers:
    """Exclusive wall time per part: a part's clock pauses while a nested part runs."""

    def __init__(self):
        self.total = {k: 0.0 for k in PARTS}
        self.stack: list[list] = []

    def wrap(self, name, fn):
        def timed(*a, **kw):
            self.stack.append(0.0)              # time spent in nested parts
            start = time.perf_counter()
            try:
                return fn(*a, **kw)
            finally:
                elapsed = time.perf_counter() - start
                child = self.stack.pop()
                self.total[name] += elapsed - child
                if self.stack:
                    self.stack[-1] += elapsed
        return timed


def _breakdown(env, steps: int) -> dict:
    """ms per step of each part of real env steps (random actions), plus the TorchRL/other remainder."""
    timers = _Timers()
    wrapped = [m for m in PARTS.values() if m and hasattr(env, m)]      # (older envs lack some parts)
    for part, meth in PARTS.items():
        if meth in wrapped:
            setattr(env, meth, timers.wrap(part, getattr(env, meth)))
    batch_step = env.batch.step
    env.batch.step = timers.wrap("physics", batch_step)
    n = env.N
    a = torch.zeros(n, env.spec.num_joints)
    gen = torch.Generator().manual_seed(1)
    td = env.reset()
    for k in timers.total:
        timers.total[k] = 0.0
    total = 0.0
    try:
        for _ in range(steps):
            td["action"] = a.uniform_(-1, 1, generator=gen)
            s = time.perf_counter()
            _, td = env.step_and_maybe_reset(td)
            total += time.perf_counter() - s
    finally:
        for meth in wrapped:
            delattr(env, meth)
        env.batch.step = batch_step
    out = {k: 1000 * v / steps for k, v in timers.total.items()}
    out["torchrl_and_rest"] = 1000 * total / steps - sum(out.values())
    out["total"] = 1000 * total / steps
    return {k: float(np.round(v, 3)) for k, v in out.items()}
