"""Privileged PPO teacher, TorchRL all the way (the sota-implementations/ppo loop on one screen).

env (TrackingEnv + RewardSum) → ``Collector`` (``backend="process"`` with ``ppo.collectors`` > 1) → GAE →
``TensorDictReplayBuffer(LazyTensorStorage, SamplerWithoutReplacement)`` → ``ClipPPOLoss`` → Adam.
Actor and critic read ``observation`` (deployable) and ``privileged``, normalised by a shared running
mean/std (:class:`RunningNorm`, buffers of the policy: synced to collector workers with the weights and saved
in checkpoints). Actions: a Gaussian with a state-independent learnable std. Checkpoints hold the networks,
normaliser, optimiser, iteration, env step counter (→ λ) and the adaptive sampler's failure statistics.
"""

from __future__ import annotations

import json
import math
import time
from functools import partial
from pathlib import Path

import torch
from tensordict.nn import TensorDictModule
from torch import nn

OBS_KEYS = ("observation", "privileged")


class RunningNorm(nn.Module):
    """Running mean/std of the concatenated observation (updated by the trainer, not by forward)."""

    def __init__(self, dim: int, clip: float = 10.0):
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("var", torch.ones(dim))
        self.register_buffer("count", torch.tensor(1e-4))
        self.clip = clip

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        x = x.reshape(-1, x.shape[-1])
        n, mean, var = x.shape[0], x.mean(0), x.var(0, unbiased=False)
        total = self.count + n
        delta = mean - self.mean
        # in place: the loss module and collector workers share these buffers
        self.var.copy_((self.var * self.count + var * n + delta.square() * self.count * n / total) / total)
        self.mean.add_(delta * n / total)
        self.count.copy_(total)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return ((x - self.mean) / (self.var + 1e-8).sqrt()).clamp(-self.clip, self.clip)


def _mlp(din: int, dout: int, hidden: list[int]) -> nn.Sequential:
    layers, d = [], din
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ELU()]
        d = h
    layers.append(nn.Linear(d, dout))
    return nn.Sequential(*layers)


class ActorNet(nn.Module):
    def __init__(self, norm: RunningNorm, din: int, dout: int, hidden: list[int], init_std: float):
        super().__init__()
        self.norm, self.net = norm, _mlp(din, dout, hidden)
        self.log_std = nn.Parameter(torch.full((dout,), math.log(init_std)))
        with torch.no_grad():
            self.net[-1].weight.mul_(0.01)
            self.net[-1].bias.zero_()

    def forward(self, obs: torch.Tensor, priv: torch.Tensor):
        loc = self.net(self.norm(torch.cat([obs, priv], -1)))
        return loc, self.log_std.exp().expand_as(loc)


class CriticNet(nn.Module):
    def __init__(self, norm: RunningNorm, din: int, hidden: list[int]):
        super().__init__()
        self.norm, self.net = norm, _mlp(din, 1, hidden)

    def forward(self, obs: torch.Tensor, priv: torch.Tensor):
        return self.net(self.norm(torch.cat([obs, priv], -1)))


def make_env(cfg, clips=None, num_envs=None, seed=0, steps_done=0, env_cls=None):
    """The training env: TrackingEnv (or ``env_cls``, called like it) + RewardSum + StepCounter, stepped on the
    env's torch threads."""
    from torchrl.envs import Compose, RewardSum, StepCounter, TransformedEnv

    from xmorph.track.env import TrackingEnv, _torch_threads

    class _Env(TransformedEnv):
        # TorchRL's bookkeeping of the wrapper (the partial-reset merge, the transforms) on the env's threads too
        def step(self, tensordict):
            with _torch_threads(cfg.env.torch_threads):
                return super().step(tensordict)

        def reset(self, tensordict=None, **kwargs):
            with _torch_threads(cfg.env.torch_threads):
                return super().reset(tensordict, **kwargs)

        def step_and_maybe_reset(self, tensordict):
            with _torch_threads(cfg.env.torch_threads):
                return super().step_and_maybe_reset(tensordict)

    base = (env_cls or TrackingEnv)(cfg, clips=clips, num_envs=num_envs, seed=seed)
    base.steps_done = steps_done
    return _Env(base, Compose(RewardSum(), StepCounter()))


def make_agent(cfg, obs_dim: int, priv_dim: int, action_spec):
    """(actor, critic, norm): ProbabilisticActor (IndependentNormal) and ValueOperator over OBS_KEYS."""
    from torchrl.modules import IndependentNormal, ProbabilisticActor, ValueOperator

    din, dout = obs_dim + priv_dim, action_spec.shape[-1]
    norm = RunningNorm(din)
    actor_net = TensorDictModule(ActorNet(norm, din, dout, cfg.ppo.hidden, cfg.ppo.init_std), in_keys=list(OBS_KEYS),
                                 out_keys=["loc", "scale"])
    actor = ProbabilisticActor(actor_net, in_keys=["loc", "scale"], spec=action_spec, distribution_class=IndependentNormal,
                               return_log_prob=True)
    critic = ValueOperator(CriticNet(norm, din, cfg.ppo.hidden), in_keys=list(OBS_KEYS))
    return actor, critic, norm


def train_teacher(cfg, out_dir: str | Path, iterations: int | None = None, resume: bool = False, clips=None,
                  wandb_mode: str = "disabled", progress: bool = True, log=print, env_fn=None, init_actor=None,
                  row_fn=None) -> dict:
    """Train the privileged teacher; returns a summary. Writes ``out_dir/{checkpoint.pt, history.jsonl}``.

    ``ppo.threads`` > 0 runs it all on that many torch threads (intra-op threading of these small networks
    and tensors on a loaded 2-core CPU is several times *slower* than one thread).
    Task training (``xmorph.downstream``) reuses this loop: ``env_fn`` replaces :func:`make_env` (same
    arguments), ``init_actor`` is a checkpoint whose actor (and observation normaliser) starts a fresh run
    (warm start), ``row_fn(data, env)`` adds fields to each history row."""
    from xmorph.track.env import _torch_threads

    with _torch_threads(cfg.ppo.threads):
        return _train_teacher(cfg, out_dir, iterations, resume, clips, wandb_mode, progress, log, env_fn or make_env,
                              init_actor, row_fn)


def open_run(out_dir, resume: bool, seed: int) -> tuple[Path, Path, dict | None, int]:
    """A training run's folder (created), its ``checkpoint.pt`` path, the checkpoint's state when resuming from
    one (else None) and the iteration to start at; seeds torch."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ckpt_path = out / "checkpoint.pt"
    torch.manual_seed(seed)
    state = torch.load(ckpt_path, weights_only=False) if resume and ckpt_path.is_file() else None
    return out, ckpt_path, state, state["iteration"] if state else 0


def _train_teacher(cfg, out_dir, iterations, resume, clips, wandb_mode, progress, log, make_env, init_actor,
                   row_fn) -> dict:
    from torchrl.collectors import Collector
    from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
    from torchrl.data.replay_buffers.samplers import SamplerWithoutReplacement
    from torchrl.objectives import ClipPPOLoss
    from torchrl.objectives.value import GAE
    from tqdm import tqdm

    p = cfg.ppo
    iterations = p.iterations if iterations is None else iterations
    out, ckpt_path, state, start_it = open_run(out_dir, resume, p.seed)
    k = max(1, p.collectors)
    n_env = cfg.env.num_envs
    per = n_env // k
    env = make_env(cfg, clips, per, p.seed, steps_done=start_it * p.steps_per_env)
    if state:
        env.base_env.load_extra_state(state["env"])
    spec = env.base_env.observation_spec
    actor, critic, norm = make_agent(cfg, spec["observation"].shape[-1], spec["privileged"].shape[-1], env.action_spec)
    optim = torch.optim.Adam(list(actor.parameters()) + [q for q in critic.parameters()
                                                         if all(q is not a for a in actor.parameters())], lr=p.lr)
    if state:
        actor.load_state_dict(state["actor"])
        critic.load_state_dict(state["critic"])
        optim.load_state_dict(state["optim"])
    elif init_actor is not None:
        actor.load_state_dict(torch.load(init_actor, weights_only=False)["actor"])
    frames = per * k * p.steps_per_env
    if k == 1:
        collector = Collector(env, actor, frames_per_batch=frames, total_frames=-1, auto_register_policy_transforms=False)
    else:  # worker processes, each with its own batched env of n_env / k worlds
        # TorchRL starts its workers with the global multiprocessing start method (spawn unless set)
        torch.multiprocessing.set_start_method(p.start_method, force=True)
        makers = [partial(make_env, cfg, clips, per, p.seed + 1000 * i, start_it * p.steps_per_env) for i in range(k)]
        collector = Collector(makers, actor, backend="process", num_collectors=k, sync=True, frames_per_batch=frames,
                              total_frames=-1, auto_register_policy_transforms=False)
    adv = GAE(gamma=p.gamma, lmbda=p.lmbda, value_network=critic, average_gae=False)
    loss_fn = ClipPPOLoss(actor, critic, clip_epsilon=p.clip_epsilon, entropy_coeff=p.entropy_coef,
                          critic_coeff=p.critic_coef, loss_critic_type="l2", normalize_advantage=True)
    buffer = TensorDictReplayBuffer(storage=LazyTensorStorage(frames), sampler=SamplerWithoutReplacement(),
                                    batch_size=max(1, frames // p.minibatches))
    run = _wandb(cfg, out, wandb_mode)
    hist = out / "history.jsonl"
    if not resume and hist.exists():
        hist.unlink()
    started = time.time()
    bar = tqdm(total=iterations, initial=start_it, disable=not progress, desc="teacher")
    summary = {}
    it = start_it
    for data in collector:
        if it >= iterations:
            break
        norm.update(torch.cat([data[key] for key in OBS_KEYS], -1))
        for _ in range(p.epochs):
            with torch.no_grad():
                adv(data)
            buffer.extend(data.reshape(-1))
            for _ in range(p.minibatches):
                losses = loss_fn(buffer.sample())
                total = losses["loss_objective"] + losses["loss_critic"] + losses["loss_entropy"]
                optim.zero_grad()
                total.backward()
                nn.utils.clip_grad_norm_(optim.param_groups[0]["params"], p.max_grad_norm)
                optim.step()
        collector.update_policy_weights_()
        it += 1
        row = _stats(data, it, env, time.time() - started, losses)
        if row_fn is not None:
            row.update(row_fn(data, env))
        with hist.open("a") as fh:
            fh.write(json.dumps(row) + "\n")
        if run is not None:
            run.log(row, step=it)
        bar.update(1)
        bar.set_postfix(ret=f"{row['reward_per_step']:.3f}", surv=f"{row['survival']:.2f}", lam=f"{row['prior']:.2f}")
        summary = row
        if it % p.save_every == 0 or it >= iterations:
            _save(ckpt_path, it, actor, critic, optim, env, cfg)
        if p.time_limit_s and time.time() - started > p.time_limit_s:
            log(f"time limit {p.time_limit_s:.0f} s reached at iteration {it}")
            break
    _save(ckpt_path, it, actor, critic, optim, env, cfg)
    bar.close()
    collector.shutdown()
    if run is not None:
        run.finish()
    return {"iterations": it, "checkpoint": str(ckpt_path), "history": str(hist), "last": summary}


def _stats(data, it, env, elapsed, losses) -> dict:
    nxt = data["next"]
    done = nxt["done"].squeeze(-1)
    term = nxt["terminated"].squeeze(-1)
    n_done = int(done.sum())
    ep_ret = float(nxt["episode_reward"][done].mean()) if n_done else float("nan")
    ep_len = float(nxt["step_count"][done].float().mean()) if n_done else float("nan")
    base = env.base_env
    return {"iteration": it, "frames": int(data.numel()), "time_s": round(elapsed, 1),
            "reward_per_step": float(nxt["reward"].mean()), "episode_return": ep_ret, "episode_len": ep_len,
            "survival": 1.0 - (int(term.sum()) / n_done if n_done else 0.0),
            "joint_err_deg": float(nxt["joint_err"].mean()) * 180 / math.pi, "vel_err": float(nxt["vel_err"].mean()),
            "prior": base.prior_at(it - 1), "loss_objective": float(losses["loss_objective"].detach()),
            "loss_critic": float(losses["loss_critic"].detach()),
            "entropy": float(losses.get("entropy", torch.tensor(0.0)).detach())}


def _save(path, it, actor, critic, optim, env, cfg) -> None:
    tmp = Path(str(path) + ".tmp")
    torch.save({"iteration": it, "actor": actor.state_dict(), "critic": critic.state_dict(), "optim": optim.state_dict(),
                "env": env.base_env.extra_state(), "robot": cfg.robot, "recipe": cfg.file, "cfg": cfg}, tmp)
    tmp.replace(path)


def _wandb(cfg, out: Path, mode: str):
    if mode in ("disabled", "off", None):
        return None
    import wandb

    return wandb.init(project="xmorph", name=f"teacher-{cfg.robot}", dir=str(out), mode=mode,
                      config={"robot": cfg.robot, "recipe": cfg.file})


def load_teacher(cfg, checkpoint: str | Path, env):
    """(actor, critic) from a checkpoint, for ``env`` (a TrackingEnv or its TransformedEnv)."""
    base = getattr(env, "base_env", env)
    spec = base.observation_spec
    actor, critic, _ = make_agent(cfg, spec["observation"].shape[-1], spec["privileged"].shape[-1], base.action_spec)
    state = torch.load(checkpoint, weights_only=False)
    actor.load_state_dict(state["actor"])
    critic.load_state_dict(state["critic"])
    return actor, critic
