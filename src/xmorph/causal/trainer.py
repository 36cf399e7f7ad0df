"""Training of the causal student on paired clips: autoregressive rollouts with the student's own outputs.

Each sample is ``rollout`` consecutive frames of one clip (clips drawn evenly, so long clips do not
dominate; the start uniform in the clip) with the k − 1 source frames before it (clip starts padded with
the first frame, like the runtime's warm start). With the stateful GRU (``recurrence: stream``) this is
truncated BPTT: the GRU starts from zero k − 1 frames before the rollout, runs over the warm-up and the
rollout, and gradients flow through both. The first step's context is the reference itself; every later
step is fed the student's own previous predictions (detached). With probability ``prev_noise_prob`` a
context frame gets Gaussian noise of std ``prev_noise_std`` (normalised units), so the student learns
to recover from its own errors instead of drifting at run time. The run directory holds
``checkpoint.pt`` (latest; ``resume`` continues from it), ``config.json`` and ``metrics.jsonl``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import torch
from tensordict import TensorDict

from xmorph.causal.config import CausalConfig
from xmorph.causal.data import Pair, causal_source_features, target_features
from xmorph.causal.losses import CausalLoss, total_loss
from xmorph.causal.model import CausalStudent, CausalStudentNet
from xmorph.motion.dataset import FeatureStats, split_by_clip
from xmorph.motion.features import FeatureLayout
from xmorph.spec.yaml_io import write_text_atomic


@dataclass
class Prepared:
    names: list[str]
    source: list[torch.Tensor]   # normalised causal source features [T, C_s] float32
    target: list[torch.Tensor]   # normalised target features [T, C_t] float32


def fit_stats(pairs: list[Pair], height: bool) -> tuple[FeatureStats, FeatureStats]:
    s0, t0 = pairs[0].source, pairs[0].target
    src = FeatureStats.fit([causal_source_features(p.source) for p in pairs],
                           FeatureLayout(len(s0.joint_names)).channel_names(s0.joint_names))
    tgt = FeatureStats.fit([target_features(p.target, height) for p in pairs],
                           FeatureLayout(len(t0.joint_names), height=height).channel_names(t0.joint_names))
    return src, tgt


def prepare(pairs: list[Pair], src_stats: FeatureStats, tgt_stats: FeatureStats, height: bool) -> Prepared:
    return Prepared([p.name for p in pairs],
                    [src_stats.normalize(causal_source_features(p.source)).float() for p in pairs],
                    [tgt_stats.normalize(target_features(p.target, height)).float() for p in pairs])


class WindowSampler:
    """Batches of (source [B, k−1+L, C_s], target [B, ℓ+L, C_t]); clip starts edge-padded like the runtime."""

    def __init__(self, data: Prepared, history: int, prev: int, rollout: int):
        keep = [i for i, s in enumerate(data.source) if s.shape[0] >= rollout]
        if not keep:
            raise ValueError(f"no training clip has ≥ {rollout} frames")
        self.k, self.p, self.length = history, prev, rollout
        src = [torch.cat([data.source[i][:1].expand(history - 1, -1), data.source[i]]) for i in keep]
        tgt = [torch.cat([data.target[i][:1].expand(prev, -1), data.target[i]]) for i in keep]
        self.src, self.tgt = torch.cat(src), torch.cat(tgt)
        self.src_off = torch.tensor([0] + [s.shape[0] for s in src]).cumsum(0)[:-1]
        self.tgt_off = torch.tensor([0] + [t.shape[0] for t in tgt]).cumsum(0)[:-1]
        self.frames = torch.tensor([data.source[i].shape[0] for i in keep])

    def sample(self, batch: int, gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        clip = torch.randint(len(self.frames), (batch,), generator=gen)
        start = (torch.rand(batch, generator=gen) * (self.frames[clip] - self.length + 1)).long()
        s_idx = self.src_off[clip, None] + start[:, None] + torch.arange(self.k - 1 + self.length)
        t_idx = self.tgt_off[clip, None] + start[:, None] + torch.arange(self.p + self.length)
        return self.src[s_idx], self.tgt[t_idx]


def _noisy(x: torch.Tensor, std: float, prob: float, gen: torch.Generator) -> torch.Tensor:
    if std <= 0 or prob <= 0:
        return x
    mask = (torch.rand(x.shape[0], *([1] * (x.ndim - 1)), generator=gen) < prob).to(x)
    return x + torch.randn(x.shape, generator=gen).to(x) * std * mask


def rollout_loss(net: CausalStudentNet, loss: CausalLoss, src: torch.Tensor, tgt: torch.Tensor, std: float,
                 prob: float, gen: torch.Generator) -> TensorDict:
    """Named loss terms of one autoregressive rollout (see the module docstring)."""
    p = net.prev_outputs
    hidden = net.encode_sequence(src)[:, -(tgt.shape[1] - p):]   # stream: the first k − kernel are the GRU warm-up
    prev = _noisy(tgt[:, :p], std, prob, gen)
    preds = []
    for step in range(hidden.shape[1]):
        y = net.decode(hidden[:, step], prev)
        preds.append(y)
        prev = torch.cat([prev[:, 1:], _noisy(y.detach(), std, prob, gen).unsqueeze(1)], dim=1)
    td = TensorDict({"pred": torch.stack(preds, 1), "target": tgt[:, p:], "prev_target": tgt[:, p - 1:p]},
                    batch_size=[src.shape[0]])
    return loss(td)


@torch.no_grad()
def evaluate(student: CausalStudent, data: Prepared, tgt_stats: FeatureStats, num_joints: int) -> dict[str, float]:
    """Whole-clip autoregressive rollouts vs the references: joint MAE (deg), root-velocity RMSE (m/s), yaw-rate RMSE."""
    was = student.training
    student.eval()
    seq = student.set_recurrent_mode(True)
    err_q, err_v, err_w, frames = 0.0, 0.0, 0.0, 0
    for src, tgt in zip(data.source, data.target):
        td = seq(TensorDict({"source": src[None]}, batch_size=[1, src.shape[0]]))
        pred = tgt_stats.denormalize(td["target"][0].double())
        ref = tgt_stats.denormalize(tgt.double())
        n = num_joints
        err_q += (pred[:, :n] - ref[:, :n]).abs().mean(-1).sum().item()
        err_v += (pred[:, n:n + 3] - ref[:, n:n + 3]).pow(2).sum(-1).sum().item()
        err_w += (pred[:, n + 3] - ref[:, n + 3]).pow(2).sum().item()
        frames += src.shape[0]
    student.train(was)
    frames = max(frames, 1)
    return {"joint_mae_deg": math.degrees(err_q / frames), "root_vel_rmse": math.sqrt(err_v / frames),
            "yaw_rate_rmse": math.sqrt(err_w / frames), "frames": frames}


def _device(name: str) -> torch.device:
    return torch.device("cuda" if name == "auto" and torch.cuda.is_available() else ("cpu" if name == "auto" else name))


def train_causal(pairs: list[Pair], out: str | Path, cfg: CausalConfig, limits: np.ndarray, *, task: str = "",
                 resume: bool = False, progress: Callable[[dict], None] | None = None) -> dict:
    """Train (or resume) a student in ``out``; returns the final summary (also in ``metrics.jsonl``)."""
    threads = torch.get_num_threads()
    if cfg.train.threads:
        torch.set_num_threads(cfg.train.threads)
    try:
        return _train(pairs, Path(out), cfg, limits, task, resume, progress)
    finally:
        torch.set_num_threads(threads)


def _train(pairs, out: Path, cfg: CausalConfig, limits, task, resume, progress) -> dict:
    tc = cfg.train
    ckpt_path = out / "checkpoint.pt"
    device = _device(tc.device)
    state = torch.load(ckpt_path, weights_only=False) if resume and ckpt_path.exists() else None
    height = cfg.model.target_height
    if state is None:
        train_names, val_names = split_by_clip([p.name for p in pairs], tc.val_fraction, tc.seed)
        src_stats, tgt_stats = fit_stats([p for p in pairs if p.name in train_names], height)
    else:
        train_names, val_names = state["split"]["train"], state["split"]["val"]
        src_stats, tgt_stats = (FeatureStats(**state["stats"][k]) for k in ("source", "target"))
    by_name = {p.name: p for p in pairs}
    train = prepare([by_name[n] for n in train_names if n in by_name], src_stats, tgt_stats, height)
    val = prepare([by_name[n] for n in val_names if n in by_name], src_stats, tgt_stats, height)
    p0 = pairs[0]
    n_t = len(p0.target.joint_names)
    torch.manual_seed(tc.seed)
    net = CausalStudentNet(src_stats.mean.numel(), tgt_stats.mean.numel(), cfg.model).to(device)
    student = CausalStudent(net)
    loss = CausalLoss(n_t, tgt_stats.mean, tgt_stats.std, torch.as_tensor(limits), cfg.loss).to(device)
    opt = torch.optim.AdamW(net.parameters(), lr=tc.lr, weight_decay=tc.weight_decay)
    sampler = WindowSampler(train, cfg.model.history, cfg.model.prev_outputs, tc.rollout)
    steps = tc.steps or tc.epochs * max(1, math.ceil(sum(int(f) for f in sampler.frames) / (tc.batch_size * tc.rollout)))
    gen = torch.Generator().manual_seed(tc.seed)
    step, best = 0, None
    if state is not None:
        net.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        gen.set_state(state["generator"])
        step, best = state["step"], state.get("best")
    meta = {"task": task, "source_robot": p0.source.robot, "target_robot": p0.target.robot,
            "source_joints": list(p0.source.joint_names), "target_joints": list(p0.target.joint_names),
            "fps": p0.source.fps, "target_height": height, "limits": np.asarray(limits).tolist(),
            "start_height": float(np.mean([float(p.target.root_pos[0, 2]) for p in pairs]))}

    def save(summary: dict | None = None) -> None:
        torch.save({"model": net.state_dict(), "optimizer": opt.state_dict(), "generator": gen.get_state(),
                    "step": step, "steps": steps, "best": best, "config": cfg.to_dict(), "meta": meta,
                    "split": {"train": train_names, "val": val_names},
                    "stats": {k: {"mean": s.mean, "std": s.std, "channel_names": s.channel_names}
                              for k, s in (("source", src_stats), ("target", tgt_stats))},
                    "summary": summary}, out / ".checkpoint.tmp")
        (out / ".checkpoint.tmp").replace(ckpt_path)

    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "config.json", json.dumps(cfg.to_dict(), indent=1))
    log = (out / "metrics.jsonl").open("a")
    start, record = time.perf_counter(), {}
    net.train()
    stopped = False
    while step < steps and not stopped:
        src, tgt = sampler.sample(tc.batch_size, gen)
        terms = rollout_loss(net, loss, src.to(device), tgt.to(device), tc.prev_noise_std, tc.prev_noise_prob, gen)
        total = total_loss(terms)
        opt.zero_grad(set_to_none=True)
        total.backward()
        if tc.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(net.parameters(), tc.grad_clip)
        opt.step()
        step += 1
        stopped = bool(tc.time_budget_s) and time.perf_counter() - start > tc.time_budget_s
        final = stopped or step == steps
        if step % tc.log_every == 0 or final or step % tc.val_every == 0:
            record = {"step": step, "steps": steps, "loss": total.item(), **{k: v.item() for k, v in terms.items()},
                      "elapsed_s": round(time.perf_counter() - start, 2)}
            if val.names and (step % tc.val_every == 0 or final):
                record["val"] = evaluate(student, val, tgt_stats, n_t)
                if best is None or record["val"]["joint_mae_deg"] < best:
                    best = record["val"]["joint_mae_deg"]
            log.write(json.dumps(record) + "\n")
            log.flush()
            if progress:
                progress(record)
        if step % tc.ckpt_every == 0:
            save()
    net.eval()
    summary = {"run": str(out), "steps": step, "stopped_by": "time_budget" if stopped else "steps",
               "train_clips": len(train.names), "val_clips": len(val.names), "last": record,
               "val": evaluate(student, val, tgt_stats, n_t) if val.names else None}
    save(summary)
    log.close()
    return summary


def load_student(run: str | Path) -> tuple[CausalStudent, dict, FeatureStats, FeatureStats, CausalConfig]:
    """(student in eval mode, meta, source stats, target stats, config) of a run directory or checkpoint file."""
    path = Path(run)
    path = path / "checkpoint.pt" if path.is_dir() else path
    state = torch.load(path, weights_only=False, map_location="cpu")
    saved = state["config"]
    if "recurrence" not in saved.get("model", {}):   # written before stateful streaming: the windowed GRU
        saved = {**saved, "model": {**saved.get("model", {}), "recurrence": "window"}}
    cfg = CausalConfig.from_dict(saved)
    src_stats, tgt_stats = (FeatureStats(**state["stats"][k]) for k in ("source", "target"))
    net = CausalStudentNet(src_stats.mean.numel(), tgt_stats.mean.numel(), cfg.model)
    net.load_state_dict(state["model"])
    return CausalStudent(net).eval(), state["meta"], src_stats, tgt_stats, cfg
