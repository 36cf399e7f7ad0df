"""Prior vs from-scratch: per-variant figures over seeds, learning curves, and a video of a successful episode.

Input: a training root ``<root>/<prior>/seed<k>/{run.json, history.jsonl}`` (``xmorph train task --out``).
Per variant: the final evaluation (success rate, task return; mean and 95 % t-interval over seeds), the env
steps to the first training episode that reached the goal (over the seeds that got one; and the same counting
only iterations with λ = 0, i.e. without the action prior's help), and learning curves vs env steps.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from xmorph.downstream import PRIORS
from xmorph.errors import XMorphError
from xmorph.metrics.stats import mean_ci

TRAINING_CURVES = ("success_rate", "task_reward_per_step")


def load_runs(root: str | Path) -> dict[str, list[dict]]:
    """{prior: [run record with its ``history`` rows], ...} in :data:`PRIORS` order."""
    root = Path(root)
    out: dict[str, list[dict]] = {}
    for prior in PRIORS:
        for run in sorted((root / prior).glob("seed*/run.json")):
            rec = json.loads(run.read_text())
            rec["history"] = [json.loads(line) for line in (run.parent / "history.jsonl").read_text().splitlines() if line]
            rec["dir"] = str(run.parent)
            out.setdefault(prior, []).append(rec)
    if not out:
        raise XMorphError(f"{root}: no runs (<prior>/seed<k>/run.json) — train them with "
                          "`xmorph train task --recipe R --prior none action --seeds 3 --out DIR`")
    return out


def first_success(history: list[dict], unassisted: bool = False) -> float:
    """Env steps at the end of the first iteration with a successful episode (NaN: none); ``unassisted``: only
    iterations with λ = 0 count (the action prior no longer moves the joints)."""
    for row in history:
        if unassisted and row.get("prior", 0.0) > 0:
            continue
        if row.get("successes", 0) > 0:
            return float(row["env_steps"])
    return math.nan


def summarise(runs: dict[str, list[dict]]) -> dict:
    """Per-variant figures (see the module docstring) and the curves (mean over seeds per iteration)."""
    variants = {}
    for prior, recs in runs.items():
        first = [first_success(r["history"]) for r in recs]
        first0 = [first_success(r["history"], unassisted=True) for r in recs]
        succ = mean_ci([r["eval"]["success_rate"] for r in recs])
        ret = mean_ci([r["eval"]["task_return"] for r in recs])
        fell = mean_ci([r["eval"]["fell"] for r in recs])
        to_goal = mean_ci([r["eval"]["steps_to_goal"] for r in recs])
        steps = mean_ci(first)
        steps0 = mean_ci(first0)
        variants[prior] = {
            "seeds": [r["seed"] for r in recs], "reference": recs[0].get("reference"),
            "env_steps": max(r["history"][-1]["env_steps"] for r in recs if r["history"]),
            "eval_success": succ[0], "eval_success_ci95": succ[1], "eval_return": ret[0], "eval_return_ci95": ret[1],
            "eval_success_per_seed": [r["eval"]["success_rate"] for r in recs],
            "eval_fell": fell[0], "eval_fell_ci95": fell[1], "eval_steps_to_goal": to_goal[0],
            "eval_steps_to_goal_ci95": to_goal[1],
            "first_success_steps": steps[0], "first_success_ci95": steps[1],
            "seeds_with_success": int(sum(not math.isnan(x) for x in first)),
            "first_success_unassisted_steps": steps0[0], "first_success_unassisted_ci95": steps0[1],
            "seeds_with_unassisted_success": int(sum(not math.isnan(x) for x in first0)),
            "curves": _curves(recs)}
    return variants


def _curves(recs: list[dict], window: int = 5) -> dict:
    """Per iteration over seeds: env steps, and mean / CI of each of :data:`TRAINING_CURVES` (moving average of
    ``window`` iterations per seed first; iterations where no episode ended hold the last value)."""
    n = min(len(r["history"]) for r in recs)
    out = {"env_steps": [row["env_steps"] for row in recs[0]["history"][:n]]}
    for key in TRAINING_CURVES:
        per_seed = []
        for r in recs:
            v = np.array([row.get(key, math.nan) for row in r["history"][:n]], dtype=float)
            for i in range(len(v)):         # hold the last value where no episode ended
                if math.isnan(v[i]):
                    v[i] = v[i - 1] if i else 0.0
            per_seed.append(np.array([v[max(0, i - window + 1):i + 1].mean() for i in range(n)]))
        stats = [mean_ci(col) for col in np.stack(per_seed, 1)]
        out[key] = [s[0] for s in stats]
        out[key + "_ci95"] = [0.0 if math.isnan(s[1]) else s[1] for s in stats]
    return out


def plot_curves(variants: dict, out: str | Path, title: str = "") -> Path:
    """Success rate and task reward per step vs env steps, mean ± 95 % CI over seeds, one line per variant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for prior, v in variants.items():
        c = v["curves"]
        x = np.asarray(c["env_steps"], dtype=float)
        for ax, key in zip(axes, TRAINING_CURVES):
            m, h = np.asarray(c[key]), np.asarray(c[key + "_ci95"])
            ax.plot(x, m, label=f"{prior} ({len(v['seeds'])} seeds)")
            ax.fill_between(x, m - h, m + h, alpha=0.2)
    axes[0].set_ylabel("training success rate")
    axes[1].set_ylabel("task reward per step")
    for ax in axes:
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    tmp = out.with_name(out.stem + ".tmp" + out.suffix)
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(out)
    return out


def render_success(recipe, profile, run_dir: str | Path, out: str | Path, size: tuple[int, int] = (320, 240)) -> dict:
    """A GIF/MP4 of the first successful evaluation episode of ``run_dir`` (the scene model, its recorded qpos and
    mocap poses; camera from the side). Returns {"video": path, "world": i} or {"video": None} when none succeeded."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    from xmorph.downstream.train import evaluate_run
    from xmorph.viz.video import _write

    res = evaluate_run(recipe, profile, Path(run_dir) / "checkpoint.pt", seed=7, record=True)
    ok = np.flatnonzero(res["success"])
    if not len(ok):
        return {"video": None, "success_rate": res["success_rate"]}
    i = int(ok[0])
    env = res["env"]
    model = env.model
    model.vis.global_.offwidth, model.vis.global_.offheight = size
    data = mujoco.MjData(model)
    renderer = mujoco.Renderer(model, height=size[1], width=size[0])
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.azimuth, cam.elevation = 1.6, 225.0, -25.0
    step = max(1, round(1.0 / env.control_dt / 25))       # ≈ 25 fps

    def frames():
        for t in range(0, len(res["qpos"]), step):
            data.qpos[:] = res["qpos"][t, i]
            data.mocap_pos[:] = res["mocap"][t, i]
            mujoco.mj_kinematics(model, data)
            cam.lookat[:] = data.qpos[env.root_qpos[:3]] + np.array([0.25, 0.0, 0.0])
            renderer.update_scene(data, cam)
            yield renderer.render()

    out = Path(out)
    tmp = out.with_name(out.stem + ".tmp" + out.suffix)
    _write(tmp, frames(), 1.0 / (env.control_dt * step), out.suffix.lower())
    tmp.replace(out)
    renderer.close()
    return {"video": str(out), "world": i, "success_rate": res["success_rate"]}
