"""``xmorph bench fk``: batched FK throughput (forward, forward+backward) vs ``mj_kinematics`` in a loop."""

from __future__ import annotations

import time

import mujoco
import numpy as np
import torch

from xmorph.kinematics.fk import ForwardKinematics
from xmorph.kinematics.validate import random_configurations
from xmorph.sim.model import build_model
from xmorph.spec import load_robot


def _best_time(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def bench_fk(robot: str, batch: int, repeats: int = 10, threads: int = 0) -> dict:
    """Median time of one batch for each method; returns rows with configs/s and the ratio to MuJoCo."""
    if threads:
        torch.set_num_threads(threads)
    spec = load_robot(robot)
    fk = ForwardKinematics(spec)
    q, root_pos, root_quat = random_configurations(spec, batch)
    qt = torch.tensor(q, dtype=torch.float32)
    pt, rt = torch.tensor(root_pos, dtype=torch.float32), torch.tensor(root_quat, dtype=torch.float32)

    def forward():
        with torch.no_grad():
            fk(qt, pt, rt)

    def backward():
        x = qt.clone().requires_grad_(True)
        fk(x, pt, rt).pos.sum().backward()

    model_ = build_model(spec, scene=False)
    model, data = model_.model, mujoco.MjData(model_.model)
    qpos = np.tile(model.qpos0, (batch, 1))
    qpos[:, model_.qpos_index] = q
    if model_.root_qpos is not None:
        qpos[:, model_.root_qpos] = np.concatenate([root_pos, root_quat], axis=1)

    def mj_loop():
        for i in range(batch):
            data.qpos[:] = qpos[i]
            mujoco.mj_kinematics(model, data)

    times = {"mj_kinematics loop": _best_time(mj_loop, max(1, repeats // 2)),
             "xmorph FK (forward)": _best_time(forward, repeats),
             "xmorph FK (forward+backward)": _best_time(backward, repeats)}
    mj = times["mj_kinematics loop"]
    rows = [{"method": k, "ms_per_batch": 1e3 * t, "configs_per_s": batch / t, "ratio_vs_mj_kinematics": mj / t}
            for k, t in times.items()]
    return {"robot": spec.name, "batch": batch, "frames": len(fk.names), "torch_threads": torch.get_num_threads(),
            "rows": rows}
