"""``xmorph bench-env``: tracking-env steps/s with random actions vs raw ``mujoco.batch`` stepping.

The raw figure steps the same compiled model (same N, threads and decimation) with
``Batch.step(nstep=decimation, stage=mjSTAGE_POS)`` and nothing else; the ratio env/raw is the fraction
of time the env spends inside MuJoCo. Runs alternate (raw, env, raw, env, …) and the best of each is kept,
so a shared, noisy machine affects both alike.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np
import torch


def bench_env(recipe: str, robot: str | None = None, num_envs: int = 256, steps: int = 100, repeats: int = 3,
              threads: int = 0, profile_terms: bool = True) -> dict:
    from xmorph.track.config import load_track_config
    from xmorph.track.env import TrackingEnv

    overrides = {"env": {"num_envs": num_envs, "threads": threads}}
    if robot:
        overrides["robot"] = robot
    cfg = load_track_config(recipe, overrides=overrides)
    env = TrackingEnv(cfg, seed=0)
    n, dec = env.N, env.decimation
    stage = mujoco.mjtStage.mjSTAGE_POS.value
    raw_times, env_times = [], []
    action = torch.zeros(n, env.spec.num_joints)
    td = env.reset()
    gen = torch.Generator().manual_seed(0)
    for _ in range(repeats):
        env.reset()
        start = time.perf_counter()
        for _ in range(steps):
            env.batch.step(nstep=dec, stage=stage)
        raw_times.append(time.perf_counter() - start)
        env.reset()
        start = time.perf_counter()
        for _ in range(steps):
            td["action"] = action.uniform_(-1, 1, generator=gen)
            _, td = env.step_and_maybe_reset(td)
        env_times.append(time.perf_counter() - start)
    raw = n * steps / min(raw_times)
    env_rate = n * steps / min(env_times)
    result = {"robot": env.spec.name, "num_envs": n, "decimation": dec, "threads": env.batch.nthread,
              "steps": steps, "env_steps_per_s": env_rate, "raw_steps_per_s": raw, "ratio": env_rate / raw,
              "physics_steps_per_s_raw": raw * dec, "torch_threads": torch.get_num_threads()}
    if profile_terms:
        result["breakdown_ms_per_step"] = _breakdown(env, steps=max(10, steps // 4))
    return result


def _breakdown(env, steps: int) -> dict:
    """Where the time of one env step goes (ms): physics, state read, rewards, terminations, observations, rest."""
    n = env.N
    a = torch.zeros(n, env.spec.num_joints)
    stage = mujoco.mjtStage.mjSTAGE_POS.value
    parts = {"physics": 0.0, "state_read": 0.0, "rewards": 0.0, "terminations": 0.0, "observations": 0.0, "total": 0.0}
    td = env.reset()
    from xmorph.track.env import _torch_threads

    for _ in range(steps):
        with _torch_threads(env.cfg.env.torch_threads):
            _one_breakdown(env, parts, stage)
        td["action"] = a
        s = time.perf_counter()
        _, td = env.step_and_maybe_reset(td)
        parts["total"] += time.perf_counter() - s
    out = {k: 1000 * v / steps for k, v in parts.items()}
    out["other (TorchRL step/reset, action, prior, DR)"] = out["total"] - sum(out[k] for k in parts if k != "total")
    return {k: float(np.round(v, 3)) for k, v in out.items()}


def _one_breakdown(env, parts, stage):
    from xmorph.track import terms as T

    if True:
        t0 = time.perf_counter()
        env.batch.step(nstep=env.decimation, stage=stage)
        t1 = time.perf_counter()
        env._read_state(None)
        t2 = time.perf_counter()
        for term in env.cfg.rewards:
            T.REWARDS[term.term](env, **term.params)
        t3 = time.perf_counter()
        for term in env.cfg.terminations:
            T.TERMINATIONS[term.term](env, **term.params)
        t4 = time.perf_counter()
        env._observations()
        t5 = time.perf_counter()
        for k, dt in zip(("physics", "state_read", "rewards", "terminations", "observations"),
                         (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
            parts[k] += dt
