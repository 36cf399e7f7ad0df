"""Task training with and without the motion prior: the variants, the reference, the runs and their evaluation.

Variants (``--prior``), each the recipe's ``track:`` config with one change, trained by the tracking PPO loop
(:func:`xmorph.track.ppo.train_teacher`) on :class:`~xmorph.downstream.env.TaskEnv`:

* ``none``: RL from scratch, λ = 0, the task rewards only.
* ``action``: APEX decaying action prior toward the reference, λ per ``downstream.priors.action`` (the
  env's ``track.prior`` schedule, e.g. linear 1 → 0 over 40 iterations).
* ``shaping``: the tracking rewards of ``downstream.priors.shaping.rewards`` added, their weights fading
  linearly 1 → 0 over ``iterations``.
* ``warmstart``: the actor (and its observation normaliser and std) initialised from a tracker of the
  reference trained in the same task env on tracking rewards only (``priors.warmstart.tracker``, or trained
  first into ``<out>/tracker`` for ``priors.warmstart.iterations``), then the task rewards, λ = 0.

Runs: ``<out>/<prior>/seed<k>/{checkpoint.pt, history.jsonl, eval.json}``. ``history.jsonl`` rows add
``env_steps`` (cumulative), ``success_rate`` (episodes ended this iteration that reached the goal),
``task_reward_per_step`` (the task reward, without shaping: the same for every variant) and ``progress``.
``eval.json``: the final policy's mean action, λ = 0, one episode per world from the first frame.
"""

from __future__ import annotations

import copy
import glob
import json
import math
from functools import partial
from pathlib import Path

import torch

from xmorph.downstream import PRIORS
from xmorph.downstream.config import DownstreamCfg, load_downstream
from xmorph.downstream.env import TaskEnv
from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.synth import synthesize

TASK_TERMS = ("task_progress", "limb_reach", "limb_contact", "task_success")


def reference_clips(task: DownstreamCfg, spec) -> list:
    """The prior's robot reference clips (the first drives the episodes), each moved to start at the origin:

    * ``reference.retarget`` set: the X-Morph chain — source-robot (G1) clips from ``reference.clips`` or a
      ``reference.behaviour`` synthesized on the source robot → the retargeter → the corrector (if
      ``reference.correct``; then re-stepped if the recipe's ``restep.enabled``), run now;
    * else ``reference.clips``: a folder of robot clips (e.g. the pipeline's corrected output), as they are;
    * else a ``reference.behaviour`` synthesized on the robot itself — the fallback that skips the chain,
      labelled ``synth:`` in every run record (:func:`reference_source`)."""
    ref = task.reference
    if ref.retarget:
        clips = _chain(task, spec)
    elif ref.clips:
        clips = _clip_dir(task, ref.clips)
    else:
        clips = [synthesize(spec, ref.behaviour, seconds=ref.seconds, params=ref.params, seed=ref.seed).clip]
    for c in clips:
        c.check_robot(spec)
    return [start_at_origin(c) for c in clips]


def _clip_dir(task: DownstreamCfg, folder: str) -> list:
    files = sorted(Path(folder).glob("*.npz"))
    if not files:
        raise XMorphError(f"{task.file}: downstream.reference.clips {folder}: no .npz clips there — give the folder "
                          "of corrected references (xmorph run RECIPE --stages ... writes them)")
    return [MotionClip.load(f) for f in files]


def _chain(task: DownstreamCfg, spec) -> list:
    """``reference``'s source clips through the retargeter (and corrector) runs it names, for ``spec``."""
    from xmorph.correct.train import correct_clip, load_corrector
    from xmorph.retarget.infer import load_checkpoint, retarget_clips

    ref = task.reference
    net, meta = load_checkpoint(_run_dir(task, "retarget"), "cpu")
    source, target = net.robot("source"), net.robot("target")
    if target.name != spec.name:
        raise XMorphError(f"{task.file}: downstream.reference.retarget {ref.retarget} retargets {source.name} → "
                          f"{target.name}, but the task robot is {spec.name} — give a {spec.name} retargeter")
    if ref.clips:
        clips = _clip_dir(task, ref.clips)
    else:
        clips = [synthesize(source, ref.behaviour, seconds=ref.seconds, params=ref.params, seed=ref.seed,
                            fps=meta["fps"]).clip]
    clips = retarget_clips(net, clips, src="source", dst="target", fps=meta["fps"])
    if ref.correct:
        corrector = load_corrector(_run_dir(task, "correct"))
        clips = [correct_clip(corrector, c, spec, task.restep) for c in clips]
    return clips


def start_at_origin(clip):
    """``clip`` moved rigidly (xy translation + rotation about z) so its first root pose stands at the world
    origin facing +x — where the scene's object placement (``downstream.scene.pos``, world frame) expects the
    robot. A retargeted/corrected clip starts wherever its integrated root trajectory put it."""
    from xmorph.track import quat

    q0 = quat.yaw_quat(clip.root_quat[:1].double())
    offset = clip.root_pos[:1].double() * torch.tensor([1.0, 1.0, 0.0], dtype=torch.float64)
    inv = quat.conj(q0).expand(clip.num_frames, 4)
    moved = clip.slice(0, clip.num_frames)
    moved.data["root_pos"] = quat.rotate(inv, clip.root_pos.double() - offset).to(clip.root_pos.dtype)
    moved.data["root_quat"] = quat.mul(inv, clip.root_quat.double()).to(clip.root_quat.dtype)
    return moved


def _run_dir(task: DownstreamCfg, key: str) -> Path:
    """``downstream.reference.<key>``: a run directory or checkpoint; a glob pattern (``xmorph run``'s stage
    folders carry a hash, e.g. ``runs/yuna_locomanip-quick/retarget_train-*``) must match exactly one."""
    pattern = getattr(task.reference, key)
    if not any(ch in pattern for ch in "*?["):
        if not Path(pattern).exists():
            raise XMorphError(f"{task.file}: downstream.reference.{key} {pattern!r}: no such run — train it first "
                              "(`xmorph train retarget|correct` or `xmorph run RECIPE --stages …`) or fix the path")
        return Path(pattern)
    found = sorted(glob.glob(pattern))
    if len(found) != 1:
        raise XMorphError(f"{task.file}: downstream.reference.{key} {pattern!r} matches {len(found)} paths "
                          f"({', '.join(map(str, found[:4])) or 'none'}) — it must match exactly one run")
    return Path(found[0])


def reference_source(task: DownstreamCfg) -> str:
    """``synth:BEHAVIOUR`` / ``clips:DIR``, prefixed ``chain:RETARGET[+CORRECT[+restep]] <- `` for the X-Morph
    chain."""
    ref = task.reference
    base = f"clips:{ref.clips}" if ref.clips else f"synth:{ref.behaviour}"
    if not ref.retarget:
        return base
    corrected = f"+{ref.correct}" + ("+restep" if task.restep.enabled else "") if ref.correct else ""
    return f"chain:{ref.retarget}{corrected} <- {base}"


def variant_config(recipe, profile, prior: str, seed: int, iterations: int | None = None):
    """(track config, task config, shaping labels, shaping iterations) of variant ``prior``."""
    from xmorph.track.config import load_track_config

    if prior not in PRIORS and prior != "tracker":
        raise XMorphError(f"--prior {prior!r}: choose one of {', '.join(PRIORS)}")
    task, _ = load_downstream(recipe, profile)
    over: dict = {"ppo": {"seed": int(seed), "iterations": int(iterations or task.train.iterations)},
                  "prior": {"schedule": "constant", "start": 0.0}}
    shaping: tuple[str, ...] = ()
    if prior == "action":
        over["prior"] = {"start": 1.0, **task.priors.action}
    elif prior in ("shaping", "tracker"):
        over["rewards"] = copy.deepcopy(task.priors.shaping.rewards)
        shaping = tuple(task.priors.shaping.rewards) if prior == "shaping" else ()
    cfg = load_track_config(recipe, profile, over)
    if prior == "tracker":          # tracking rewards (and the regularisers) only
        cfg.rewards = [t for t in cfg.rewards if t.term not in TASK_TERMS]
    return cfg, task, shaping, task.priors.shaping.iterations


def env_factory(task: DownstreamCfg, shaping: tuple[str, ...], shaping_iterations: int):
    """A ``make_env``-compatible factory of the task env (for ``train_teacher(env_fn=...)``)."""
    from xmorph.track.ppo import make_env

    return partial(make_env, env_cls=partial(TaskEnv, task=task, shaping=shaping, shaping_iterations=shaping_iterations))


def _row(data, env) -> dict:
    nxt = data["next"]
    done = nxt["done"].squeeze(-1)
    n_done = int(done.sum())
    frames = int(data.numel())
    base = env.base_env
    return {"env_steps": int(base.steps_done) * base.N,
            "success_rate": float(nxt["task_success"].squeeze(-1)[done].mean()) if n_done else float("nan"),
            "successes": int(nxt["task_success"].squeeze(-1)[done].sum()),
            "task_reward_per_step": float(nxt["task_reward"].mean()),
            "progress": float(nxt["task_progress"].mean()), "frames": frames}


def train_variant(recipe, profile, prior: str, seed: int, out: str | Path, iterations: int | None = None,
                  tracker: str | Path | None = None, resume: bool = False, progress: bool = True, log=print) -> dict:
    """Train one (variant, seed) run into ``out`` and evaluate it; returns the run record (also ``run.json``)."""
    from xmorph.spec import load_robot
    from xmorph.track.ppo import train_teacher

    out = Path(out)
    cfg, task, shaping, shaping_its = variant_config(recipe, profile, prior, seed, iterations)
    spec = load_robot(cfg.robot)
    clips = reference_clips(task, spec)
    init = None
    if prior == "warmstart":
        init = Path(tracker or task.priors.warmstart.tracker or out.parent.parent / "tracker") / "checkpoint.pt"
        if not init.is_file():
            log(f"warmstart: training the reference tracker into {init.parent} "
                f"({task.priors.warmstart.iterations} iterations)")
            train_tracker(recipe, profile, init.parent, task.priors.warmstart.iterations, progress=progress, log=log)
    summary = train_teacher(cfg, out, resume=resume, clips=clips, progress=progress, log=log,
                            env_fn=env_factory(task, shaping, shaping_its), init_actor=init, row_fn=_row)
    evaluation = evaluate_run(recipe, profile, out / "checkpoint.pt", seed=1000 + seed)
    record = {"recipe": str(recipe), "profile": profile, "prior": prior, "seed": int(seed), "robot": cfg.robot,
              "reference": reference_source(task), "iterations": summary["iterations"], "eval": evaluation,
              "warmstart_from": str(init) if init else None}
    write_json(out / "run.json", record)
    return record


def train_tracker(recipe, profile, out: str | Path, iterations: int, seed: int = 0, progress: bool = True, log=print) -> dict:
    """The warm start's tracker: the task env, the reference, tracking rewards only, λ = 0 (``out/checkpoint.pt``)."""
    from xmorph.spec import load_robot
    from xmorph.track.ppo import train_teacher

    cfg, task, _, _ = variant_config(recipe, profile, "tracker", seed, iterations)
    clips = reference_clips(task, load_robot(cfg.robot))
    return train_teacher(cfg, out, clips=clips, progress=progress, log=log, env_fn=env_factory(task, (), 0), row_fn=_row)


def evaluate_run(recipe, profile, checkpoint: str | Path, seed: int = 0, worlds: int | None = None,
                 record: bool = False) -> dict:
    """The policy's mean action on ``eval.worlds`` worlds (one episode each from the first frame, λ = 0, the
    task rewards only). Returns success rate (goal reached, limb contact, no fall in the episode), mean task
    return, share that fell, steps to the goal; ``record`` adds per-world
    ``qpos`` / ``mocap`` trajectories ([T, N, ·] numpy) and ``success`` for videos."""
    from torchrl.envs.utils import step_mdp

    from xmorph.spec import load_robot
    from xmorph.track.env import _torch_threads
    from xmorph.track.student import _load_teacher_mean

    cfg, task, _, _ = variant_config(recipe, profile, "none", seed)
    n = int(worlds or task.eval.worlds)
    clips = reference_clips(task, load_robot(cfg.robot))
    env = env_factory(task, (), 0)(cfg, clips, n, seed)
    base = env.base_env
    base.prior_override = 0.0
    policy = _load_teacher_mean(cfg, Path(checkpoint), env)
    with _torch_threads(max(1, cfg.env.torch_threads)), torch.no_grad():
        td = env.reset()
        alive = torch.ones(n, dtype=torch.bool)
        ret = torch.zeros(n)
        reached = torch.full((n,), -1, dtype=torch.long)
        fell = torch.zeros(n, dtype=torch.bool)
        qpos, mocap = [base._qpos.copy()], [base.batch.bind("mocap_pos").copy()]
        for k in range(base.max_steps):
            td["action"] = policy(td["observation"], td["privileged"])
            td = env.step(td)
            nxt = td["next"]
            ret += torch.where(alive, nxt["task_reward"].squeeze(-1), 0.0)
            newly = alive & (nxt["task_success"].squeeze(-1) > 0) & (reached < 0)
            reached[newly] = k + 1
            done = nxt["done"].squeeze(-1)
            fell |= alive & nxt["terminated"].squeeze(-1)
            if record:
                qpos.append(base._qpos.copy())
                mocap.append(base.batch.bind("mocap_pos").copy())
            alive &= ~done
            if not bool(alive.any()):
                break
            td = step_mdp(td)
    ok = (reached >= 0) & ~fell            # reached the goal and did not fall (a termination) afterwards
    result = {"worlds": n, "success_rate": float(ok.float().mean()), "task_return": float(ret.mean()),
              "fell": float(fell.float().mean()),
              "steps_to_goal": float(reached[ok].float().mean()) if bool(ok.any()) else math.nan}
    if record:
        import numpy as np

        result.update(qpos=np.stack(qpos), mocap=np.stack(mocap), success=ok.numpy(), env=base)
    return result


def write_json(path: Path, payload: dict) -> None:
    """``payload`` as indented JSON at ``path``, written atomically (a run record is never half-written)."""
    from xmorph.spec.yaml_io import write_text_atomic

    write_text_atomic(path, json.dumps(payload, indent=2, default=float))

