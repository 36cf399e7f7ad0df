"""Deployable student tracker distilled from the privileged teacher (paper §3.4, "Student distillation").

    L_distill(φ) = E_t ‖π_φ(õ_{t−k:t}, s̃_{t:t+1}) − π_θ*(o^priv_t)‖²

* **Inputs.** The student reads only the recipe's ``policy`` observation group (deployable proprioception and
  the compact reference stream, e.g. ``ref_*: {offsets: [0, 1]}``), noised per term (the terms' ``noise:``
  amplitudes, Table 10) by :class:`StudentObservation`, flattened over its last ``student.history`` steps
  (oldest first; at a reset the buffer is filled with the first observation). The teacher reads the clean
  ``observation`` + ``privileged`` groups of the same env step, so its labels are noise-free.
* **DAgger.** Rollouts execute the teacher's action with probability β (per world and step) and the
  student's otherwise; β falls linearly from ``beta_start`` to 0 over ``beta_iterations``. Every visited
  state is labelled with the teacher's mean action and kept in a replay buffer of the last
  ``buffer_iterations`` iterations (aggregation).
* **TorchRL.** ``TransformedEnv(TrackingEnv, RewardSum, StepCounter, StudentObservation)`` →
  ``Collector`` with :class:`DaggerPolicy` → ``TensorDictReplayBuffer`` → :class:`DistillLoss`
  (a ``LossModule`` returning ``loss_distill``) → Adam.
* λ (the APEX action prior) is ``student.prior`` (0: deployment conditions) for the whole distillation.

Checkpoints (``<out>/checkpoint.pt``) hold the student, its normaliser, the optimiser, the iteration, the
env's step counter and sampler state, the (pickled) tracker config and the observation layout, so
``xmorph eval tracker`` and :mod:`xmorph.track.export` need nothing else.
"""

from __future__ import annotations

import copy
import json
import time
from pathlib import Path

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.data import Unbounded
from torchrl.envs.transforms import Transform
from torchrl.objectives import LossModule

from xmorph.track.config import ACTION_OFFSETS
from xmorph.track.ppo import ActorNet, RunningNorm, _mlp, open_run

STUDENT_KEY = "student_obs"


# ----------------------------------------------------------------------------------------- observation layout
def observation_layout(cfg, env) -> dict:
    """Names, sizes, slices and noise of the deployable observation (one frame) and of the history stack.

    ``env`` is a :class:`~xmorph.track.env.TrackingEnv` (its current state sizes the terms)."""
    from xmorph.track import terms as T

    base = getattr(env, "base_env", env)
    terms, start = [], 0
    for term in cfg.observations["policy"]:
        fn = T.OBSERVATIONS[term.term]
        dim = int(fn(base, **term.params).shape[-1])
        terms.append({"name": term.label, "term": term.term, "params": _plain(term.params), "start": start,
                      "stop": start + dim, "dim": dim, "scale": 1.0, "noise": float(term.noise),
                      "doc": (fn.__doc__ or "").strip().splitlines()[0] if fn.__doc__ else ""})
        start += dim
    spec = base.spec
    target = f"q* = {ACTION_OFFSETS[cfg.env.action_offset]} + action_scale * clip(a, -action_clip, action_clip)"
    return {
        "robot": spec.name, "frame_dim": start, "history": int(cfg.student.history),
        "input_dim": start * int(cfg.student.history),
        "input_order": "history frames oldest → newest, each frame the terms in order; at a reset every slot "
                       "holds the first observation",
        "terms": terms,
        "joint_names": list(spec.joint_names), "num_actions": int(spec.num_joints),
        "control_dt": float(base.control_dt),
        "action": {"target": target, "offset": cfg.env.action_offset,
                   "default_pose": _plain(base.default_pose), "action_scale": _plain(base.action_scale),
                   "action_clip": float(cfg.env.action_clip),
                   "kp": _gains(spec.kp, cfg.env.kp, spec.num_joints),
                   "kd": _gains(spec.kd, cfg.env.kd, spec.num_joints)},
        "frames": {"_b": "base frame", "_h": "heading (yaw-only) frame", "_w": "world, z up"},
        "normalisation": "inside the model (running mean/std of the training inputs)",
    }


def _gains(spec_gain, override, n: int) -> list[float]:
    import numpy as np

    g = np.broadcast_to(np.asarray(spec_gain if override is None else override, dtype=float), (n,))
    return [float(v) for v in g]


def _plain(x):
    if isinstance(x, torch.Tensor):
        return x.detach().double().tolist()
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    try:
        import numpy as np

        if isinstance(x, np.ndarray):
            return x.tolist()
    except ImportError:  # pragma: no cover
        pass
    return x


class StudentObservation(Transform):
    """``observation`` (clean, [N, d]) → ``student_obs`` ([N, k·d]): per-term uniform noise, k-step history.

    Stateful over the batch: ``_reset`` refills the history of the reset worlds (the ``_reset`` mask) with
    their first observation; each step shifts the buffer and appends the newest frame."""

    def __init__(self, noise: torch.Tensor, history: int = 1, enabled: bool = True, seed: int = 0,
                 in_key: str = "observation", out_key: str = STUDENT_KEY):
        super().__init__(in_keys=[in_key], out_keys=[out_key])
        self.register_buffer("noise", torch.as_tensor(noise, dtype=torch.float32))
        self.history, self.enabled = int(history), bool(enabled)
        self.gen = torch.Generator().manual_seed(seed)
        self.buf: torch.Tensor | None = None

    def _noisy(self, x: torch.Tensor) -> torch.Tensor:
        if not self.enabled or not bool((self.noise > 0).any()):
            return x
        return x + (torch.rand(x.shape, generator=self.gen) * 2 - 1) * self.noise

    def _write(self, td: TensorDictBase) -> TensorDictBase:
        td.set(self.out_keys[0], self.buf.flatten(-2).clone())
        return td

    def _call(self, next_td: TensorDictBase) -> TensorDictBase:
        x = self._noisy(next_td.get(self.in_keys[0]))
        if self.buf is None or self.buf.shape[0] != x.shape[0]:
            self.buf = x.unsqueeze(-2).repeat_interleave(self.history, -2)
        else:
            self.buf = torch.cat([self.buf[:, 1:], x.unsqueeze(-2)], -2)
        return self._write(next_td)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        x = self._noisy(tensordict_reset.get(self.in_keys[0]))
        fresh = x.unsqueeze(-2).repeat_interleave(self.history, -2)
        mask = tensordict.get("_reset", None) if tensordict is not None else None
        if self.buf is None or mask is None or self.buf.shape[0] != x.shape[0]:
            self.buf = fresh
        else:
            m = mask.reshape(-1).bool()
            self.buf = torch.where(m.view(-1, 1, 1), fresh, self.buf)
        return self._write(tensordict_reset)

    def transform_observation_spec(self, observation_spec):
        d = observation_spec[self.in_keys[0]].shape[-1]
        batch = observation_spec.shape
        observation_spec[self.out_keys[0]] = Unbounded(shape=(*batch, d * self.history), dtype=torch.float32)
        return observation_spec


def noise_vector(layout: dict) -> torch.Tensor:
    """Per-dimension noise amplitude of one observation frame."""
    v = torch.zeros(layout["frame_dim"])
    for t in layout["terms"]:
        v[t["start"]:t["stop"]] = t["noise"]
    return v


# ----------------------------------------------------------------------------------------- networks
class StudentNet(nn.Module):
    """Deterministic MLP policy on normalised inputs: ``a = MLP(norm(x))`` — what gets exported."""

    def __init__(self, din: int, dout: int, hidden: list[int]):
        super().__init__()
        self.norm, self.net = RunningNorm(din), _mlp(din, dout, list(hidden))
        with torch.no_grad():
            self.net[-1].weight.mul_(0.1)
            self.net[-1].bias.zero_()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(self.norm(x))


class TeacherMean(nn.Module):
    """The teacher's deterministic action (the Gaussian's mean)."""

    def __init__(self, actor_net: ActorNet):
        super().__init__()
        self.actor = actor_net

    def forward(self, obs: torch.Tensor, priv: torch.Tensor) -> torch.Tensor:
        return self.actor(obs, priv)[0]


class DaggerPolicy(nn.Module):
    """Collector policy: per world and step, the teacher's action with probability β, else the student's.
    Writes both (``teacher_action`` is the distillation label) and ``from_teacher``."""

    def __init__(self, student: StudentNet, teacher: TeacherMean, beta: float = 1.0):
        super().__init__()
        self.student, self.teacher = student, teacher
        self.register_buffer("beta", torch.tensor(float(beta)))

    def forward(self, student_obs, obs, priv):
        with torch.no_grad():
            a_t = self.teacher(obs, priv)
            a_s = self.student(student_obs)
        pick = torch.rand(a_t.shape[:-1] + (1,)) < self.beta
        return torch.where(pick, a_t, a_s), a_t, a_s, pick


def student_module(net: StudentNet) -> TensorDictModule:
    return TensorDictModule(net, in_keys=[STUDENT_KEY], out_keys=["student_action"])


def teacher_module(teacher: TeacherMean) -> TensorDictModule:
    return TensorDictModule(teacher, in_keys=["observation", "privileged"], out_keys=["teacher_action"])


class DistillLoss(LossModule):
    """Supervised action distillation ‖π_student(student_obs) − π_teacher(observation, privileged)‖².

    The label is ``teacher_action`` from the data (recorded by :class:`DaggerPolicy` on the visited states),
    or the ``teacher`` module's output when the data has none. Returns ``loss_distill`` (mean over samples of
    the squared error summed over actions) and ``action_mae`` (detached)."""

    def __init__(self, student: TensorDictModule, teacher: TensorDictModule | None = None):
        super().__init__()
        self.student = student
        self.teacher = teacher

    @property
    def in_keys(self):
        return [STUDENT_KEY, "teacher_action"]

    @property
    def out_keys(self):
        return ["loss_distill", "action_mae"]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        td = tensordict.copy()
        if "teacher_action" not in td.keys():
            if self.teacher is None:
                raise KeyError("DistillLoss: the data has no 'teacher_action' and no teacher module was given")
            with torch.no_grad():
                self.teacher(td)
        target = td.get("teacher_action").detach()
        pred = self.student(td).get("student_action")
        err = pred - target
        return TensorDict({"loss_distill": err.square().sum(-1).mean(), "action_mae": err.detach().abs().mean()}, [])


# ----------------------------------------------------------------------------------------- run loading
def teacher_checkpoint(run: str | Path) -> Path:
    p = Path(run)
    if p.is_dir():
        p = p / "checkpoint.pt"
    if not p.is_file():
        from xmorph.errors import XMorphError

        raise XMorphError(f"teacher {run}: no checkpoint.pt there — train one with "
                          "'xmorph train tracker --stage teacher --recipe R --out RUN'")
    return p


def _load_teacher_mean(cfg, checkpoint: Path, env) -> TeacherMean:
    from xmorph.errors import XMorphError
    from xmorph.track.ppo import load_teacher

    state = torch.load(checkpoint, weights_only=False)
    if "actor" not in state:
        raise XMorphError(f"{checkpoint}: not a teacher checkpoint (no 'actor')")
    trained = _upgrade(state["cfg"]).env.action_offset if "cfg" in state else "default"
    if trained != cfg.env.action_offset:
        raise XMorphError(f"teacher {checkpoint} commands its servos with env.action_offset {trained!r}, this recipe "
                          f"({cfg.file}) with {cfg.env.action_offset!r}: its actions would mean other joint targets — "
                          f"set track.env.action_offset: {trained} in the student's recipe")
    try:
        actor, _ = load_teacher(cfg, checkpoint, env)
    except RuntimeError as err:
        raise XMorphError(f"teacher {checkpoint} does not fit this recipe's observations / network "
                          f"(train both from the same recipe and profile): {str(err).splitlines()[0]}") from err
    nets = [m for m in actor.modules() if isinstance(m, ActorNet)]
    teacher = TeacherMean(nets[0]).eval()
    for q in teacher.parameters():
        q.requires_grad_(False)
    return teacher


def distill_config(cfg):
    """The config the distillation env runs with: clean ``observation`` (the student's noise is added by
    :class:`StudentObservation`, so the teacher's labels stay clean)."""
    cfg = copy.deepcopy(cfg)
    cfg.env.observation_noise = False
    return cfg


def make_student_env(cfg, layout: dict | None = None, clips=None, num_envs=None, seed=0, steps_done=0,
                     noise: bool | None = None):
    """``make_env`` (TrackingEnv + RewardSum + StepCounter) + :class:`StudentObservation`; returns (env, layout)."""
    from xmorph.track.ppo import make_env

    env = make_env(distill_config(cfg), clips, num_envs, seed, steps_done)
    env.base_env.prior_override = float(cfg.student.prior)
    layout = layout or observation_layout(cfg, env.base_env)
    noisy = cfg.student.observation_noise if noise is None else noise
    env.append_transform(StudentObservation(noise_vector(layout), layout["history"], noisy, seed=seed + 7))
    return env, layout


# ----------------------------------------------------------------------------------------- training
def beta_at(scfg, iteration: int) -> float:
    if scfg.beta_iterations <= 0:
        return 0.0
    return float(scfg.beta_start) * max(0.0, 1.0 - iteration / scfg.beta_iterations)


def train_student(cfg, teacher: str | Path, out_dir: str | Path, iterations: int | None = None, resume: bool = False,
                  clips=None, progress: bool = True, log=print) -> dict:
    """Distil the teacher of run ``teacher`` into a deployable student; writes ``out_dir/{checkpoint.pt,
    history.jsonl, layout.json}`` and returns a summary."""
    from torchrl.collectors import Collector
    from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
    from torchrl.data.replay_buffers.samplers import RandomSampler
    from tqdm import tqdm

    from xmorph.errors import XMorphError

    s = cfg.student
    if cfg.ppo.collectors > 1:
        raise XMorphError("student distillation runs one in-process collector (ppo.collectors > 1 is for the teacher)")
    iterations = s.iterations if iterations is None else iterations
    out, ckpt_path, state, start_it = open_run(out_dir, resume, s.seed)
    teacher_ckpt = teacher_checkpoint(teacher)
    env, layout = make_student_env(cfg, clips=clips, seed=s.seed, steps_done=start_it * s.steps_per_env)
    if state:
        env.base_env.load_extra_state(state["env"])
    tmean = _load_teacher_mean(cfg, teacher_ckpt, env)
    net = StudentNet(layout["input_dim"], layout["num_actions"], s.hidden)
    optim = torch.optim.Adam(net.parameters(), lr=s.lr)
    if state:
        net.load_state_dict(state["student"])
        optim.load_state_dict(state["optim"])
    dagger = DaggerPolicy(net, tmean, beta_at(s, start_it))
    policy = TensorDictModule(dagger, in_keys=[STUDENT_KEY, "observation", "privileged"],
                              out_keys=["action", "teacher_action", "student_action", "from_teacher"])
    n_env = env.base_env.N
    frames = n_env * s.steps_per_env
    collector = Collector(env, policy, frames_per_batch=frames, total_frames=-1, auto_register_policy_transforms=False)
    buffer = TensorDictReplayBuffer(storage=LazyTensorStorage(frames * max(1, s.buffer_iterations)),
                                    sampler=RandomSampler(), batch_size=max(1, frames // s.minibatches))
    loss_fn = DistillLoss(student_module(net), teacher_module(tmean))
    (out / "layout.json").write_text(json.dumps(layout, indent=2))
    hist = out / "history.jsonl"
    if not resume and hist.exists():
        hist.unlink()
    started = time.time()
    bar = tqdm(total=iterations, initial=start_it, disable=not progress, desc="student")
    it, row = start_it, {}
    for data in collector:
        if it >= iterations:
            break
        fresh_err = float((data["student_action"] - data["teacher_action"]).square().sum(-1).mean())
        net.norm.update(data[STUDENT_KEY])
        buffer.extend(data.select(STUDENT_KEY, "teacher_action").reshape(-1))
        net.train()
        losses = []
        for _ in range(s.epochs * s.minibatches):
            out_td = loss_fn(buffer.sample())
            optim.zero_grad()
            out_td["loss_distill"].backward()
            nn.utils.clip_grad_norm_(net.parameters(), s.max_grad_norm)
            optim.step()
            losses.append(float(out_td["loss_distill"].detach()))
        net.eval()
        row = _stats(data, it + 1, dagger, fresh_err, losses, time.time() - started)
        it += 1
        dagger.beta.fill_(beta_at(s, it))
        with hist.open("a") as fh:
            fh.write(json.dumps(row) + "\n")
        bar.update(1)
        bar.set_postfix(loss=f"{row['loss_distill']:.4f}", beta=f"{row['beta']:.2f}", surv=f"{row['survival']:.2f}")
        if it % s.save_every == 0 or it >= iterations:
            save_student(ckpt_path, it, net, optim, env, cfg, layout, teacher_ckpt)
        if s.time_limit_s and time.time() - started > s.time_limit_s:
            log(f"time limit {s.time_limit_s:.0f} s reached at iteration {it}")
            break
    save_student(ckpt_path, it, net, optim, env, cfg, layout, teacher_ckpt)
    bar.close()
    collector.shutdown()
    return {"iterations": it, "checkpoint": str(ckpt_path), "history": str(hist), "layout": str(out / "layout.json"),
            "last": row}


def _stats(data, it, dagger, fresh_err, losses, elapsed) -> dict:
    import math

    nxt = data["next"]
    done = nxt["done"].squeeze(-1)
    term = nxt["terminated"].squeeze(-1)
    n_done = int(done.sum())
    return {"iteration": it, "frames": int(data.numel()), "time_s": round(elapsed, 1),
            "beta": float(dagger.beta), "teacher_share": float(data["from_teacher"].float().mean()),
            "loss_distill": sum(losses) / max(1, len(losses)), "loss_distill_last": losses[-1] if losses else float("nan"),
            "onpolicy_action_mse": fresh_err,
            "reward_per_step": float(nxt["reward"].mean()),
            "episode_len": float(nxt["step_count"][done].float().mean()) if n_done else float("nan"),
            "survival": 1.0 - (int(term.sum()) / n_done if n_done else 0.0),
            "joint_err_deg": float(nxt["joint_err"].mean()) * 180 / math.pi, "vel_err": float(nxt["vel_err"].mean())}


def save_student(path, it, net, optim, env, cfg, layout, teacher_ckpt) -> None:
    tmp = Path(str(path) + ".tmp")
    torch.save({"kind": "student", "iteration": it, "student": net.state_dict(), "optim": optim.state_dict(),
                "env": env.base_env.extra_state(), "cfg": cfg, "layout": layout, "hidden": list(cfg.student.hidden),
                "teacher": str(teacher_ckpt), "robot": cfg.robot, "recipe": cfg.file}, tmp)
    tmp.replace(path)


def load_student(run: str | Path) -> tuple[StudentNet, dict]:
    """(net in eval mode, checkpoint state) from a student run folder or checkpoint file."""
    from xmorph.errors import XMorphError

    p = Path(run)
    p = p / "checkpoint.pt" if p.is_dir() else p
    if not p.is_file():
        raise XMorphError(f"student {run}: no checkpoint.pt there")
    state = torch.load(p, weights_only=False)
    if state.get("kind") != "student":
        raise XMorphError(f"{p}: not a student checkpoint (train one with --stage student)")
    state["cfg"] = _upgrade(state["cfg"])
    lay = state["layout"]
    net = StudentNet(lay["input_dim"], lay["num_actions"], state["hidden"])
    net.load_state_dict(state["student"])
    return net.eval(), state


def _upgrade(obj):
    """A config unpickled from an older checkpoint: dataclass fields added since then get their defaults."""
    import dataclasses

    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            if f.name not in obj.__dict__:
                if f.default is not dataclasses.MISSING:
                    setattr(obj, f.name, copy.deepcopy(f.default))
                elif f.default_factory is not dataclasses.MISSING:
                    setattr(obj, f.name, f.default_factory())
            else:
                _upgrade(getattr(obj, f.name))
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _upgrade(v)
    elif isinstance(obj, dict):
        for v in obj.values():
            _upgrade(v)
    return obj
