"""Unpaired training of the retargeter (CleanRL style: one loop, one screen).

Data: G1 clips (``source``) and target-robot clips, each split by clip into train/validation, cut into
windows (64 frames, stride 20 by default) and normalised per robot. Each step samples a batch of each,
runs :class:`RetargetLoss` (both directions), an Adam step on the generator, then one on the discriminators.

Run directory: ``last.pt`` (everything needed to resume: weights, optimisers, RNG states, step),
``best.pt`` (lowest validation loss), ``metrics.jsonl`` (one line per log/validation), ``config.json``.
Distributed: under ``torchrun`` (``WORLD_SIZE`` > 1) every rank samples its own batches and gradients are
averaged with ``all_reduce`` (gloo on CPU, nccl on CUDA); rank 0 writes the run directory.
"""

from __future__ import annotations

import json
import os
import random
import time
from pathlib import Path

import numpy as np
import torch
import torch.distributed as dist
from tensordict import TensorDict

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.dataset import FeatureStats, split_by_clip, window_set
from xmorph.motion.features import FeatureLayout, clip_to_features
from xmorph.retarget.config import RetargetConfig, config_from_dict
from xmorph.retarget.losses import RetargetLoss, generator_parameters, total_loss
from xmorph.retarget.modules import RetargetNet, feature_layout
from xmorph.spec.task import TaskSpec, load_task

VAL_WINDOWS = 256  # validation uses at most this many windows per side


def pick_device(name: str) -> torch.device:
    """``auto``: CUDA when available, else the CPU; under torchrun, plain ``cuda`` is this rank's GPU (LOCAL_RANK)."""
    if name == "auto":
        name = "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda" and "LOCAL_RANK" in os.environ:
        name = f"cuda:{int(os.environ['LOCAL_RANK'])}"
    return torch.device(name)


def _split(clips: list[MotionClip], robot, cfg: RetargetConfig, seed: int):
    """(train clips, validation clips) of one robot, split by clip name; clips shorter than a window are dropped."""
    for c in clips:
        c.check_robot(robot)
    long_enough = [c for c in clips if c.num_frames >= cfg.train.window]
    if not long_enough:
        raise XMorphError(f"no {robot.name} clip has {cfg.train.window} frames or more — add clips or lower "
                          "train.window")
    names = [c.name or f"clip{i}" for i, c in enumerate(long_enough)]
    train_names, val_names = split_by_clip(names, cfg.train.val_fraction, seed)
    train = [c for c, n in zip(long_enough, names) if n in train_names]
    val = [c for c, n in zip(long_enough, names) if n in val_names] or train[:1]
    return train, val


def fit_stats(clips: list[MotionClip], robot, layout: FeatureLayout) -> FeatureStats:
    """Per-channel statistics of ``clips`` (one robot) in the feature ``layout``."""
    return FeatureStats.fit([clip_to_features(c, layout) for c in clips], layout.channel_names(robot.joint_names))


def share_yaw_normalisation(stats: dict[str, FeatureStats], num_joints: dict[str, int], scale: float = 1.0) -> None:
    """Normalise the yaw-rate channel of both robots alike (in place): mean 0 and one std,
    std_target = max(std_target, scale·std_source), std_source = std_target / scale.

    The yaw loss asks the target to turn ``scale`` times as fast as the source. With per-robot statistics a
    source that turns much faster than the target's own clips (LAFAN1 G1: std 1.7 rad/s; synthesized Go2:
    0.3 rad/s) needs decoder outputs ~6 normalised units wide, far outside what the target's data trains
    and slow to reach at lr 1e-4. A mean of 0 keeps "no output" = "no turning" for both robots."""
    i = {s: num_joints[s] + 3 for s in stats}
    std_t = max(float(stats["target"].std[i["target"]]), scale * float(stats["source"].std[i["source"]]))
    for side, std in (("target", std_t), ("source", std_t / max(scale, 1e-6))):
        stats[side].mean = stats[side].mean.clone()
        stats[side].std = stats[side].std.clone()
        stats[side].mean[i[side]] = 0.0
        stats[side].std[i[side]] = std


def _prepare(train: list[MotionClip], val: list[MotionClip], layout: FeatureLayout, cfg: RetargetConfig,
             stats: FeatureStats):
    w_train = window_set(train, layout, cfg.train.window, cfg.train.stride, stats)["features"][:, :, :].contiguous()
    w_val = window_set(val, layout, cfg.train.window, cfg.train.stride, stats)["features"][:VAL_WINDOWS].contiguous()
    return w_train.float(), w_val.float(), stats


def speed_percentile(windows: torch.Tensor, stats: FeatureStats, n: int, pct: float) -> float:
    """The ``pct`` percentile of the horizontal root speed (m/s) over normalised windows [N, L, C]."""
    v = stats.denormalize(windows.double())[..., n: n + 2]
    return float(np.percentile(v.norm(dim=-1).numpy(), pct))


def _save(obj: dict, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def _rng_state(gen: torch.Generator) -> dict:
    return {"torch": torch.get_rng_state(), "python": random.getstate(), "numpy": np.random.get_state(),
            "sampler": gen.get_state()}


def _set_rng_state(state: dict, gen: torch.Generator) -> None:
    torch.set_rng_state(state["torch"])
    random.setstate(state["python"])
    np.random.set_state(state["numpy"])
    gen.set_state(state["sampler"])


def pearson(a: torch.Tensor, b: torch.Tensor) -> float:
    a, b = a.flatten().double(), b.flatten().double()
    a, b = a - a.mean(), b - b.mean()
    den = (a.norm() * b.norm()).item()
    return float((a * b).sum().item() / den) if den > 1e-12 else 0.0


@torch.no_grad()
def validate(loss_fn: RetargetLoss, val: dict[str, torch.Tensor], batch: int) -> dict[str, float]:
    """Mean validation loss terms, ``val_total`` (generator terms without the adversarial one) and the
    Pearson correlation of source vs retargeted forward velocity and yaw rate (``corr_vx``, ``corr_yaw``), and
    root height (``corr_z``) with the height channel."""
    net = loss_fn.net
    was_training = net.training
    net.eval()
    sums: dict[str, float] = {}
    count = 0
    n = min(len(val["source"]), len(val["target"]))
    for i in range(0, n, batch):
        td = TensorDict({(s, "features"): val[s][i: i + batch] for s in val}, batch_size=[])
        out = loss_fn(td)
        for k in loss_fn.loss_keys:
            sums[k] = sums.get(k, 0.0) + out[k].item()
        count += 1
    metrics = {f"val_{k[5:]}": v / max(count, 1) for k, v in sums.items()}
    metrics["val_total"] = sum(v for k, v in metrics.items() if k != "val_adv")
    src = val["source"]
    fake = net.denormalize("target", net.retarget(src))
    raw = net.denormalize("source", src)
    ns, nt = net.robot("source").num_joints, net.robot("target").num_joints
    metrics["corr_vx"] = pearson(raw[..., ns], fake[..., nt])
    metrics["corr_yaw"] = pearson(raw[..., ns + 3], fake[..., nt + 3])
    if net.cfg.root_height:
        z_s, z_t = net.feature_layout("source").height_channel, net.feature_layout("target").height_channel
        metrics["corr_z"] = pearson(raw[..., z_s], fake[..., z_t])
    net.train(was_training)
    return metrics


def train(task: TaskSpec | str, cfg: RetargetConfig, source_clips: list[MotionClip], target_clips: list[MotionClip],
          out: str | Path, *, resume: bool = False, progress: bool = True, log=None) -> dict:
    """Train (or resume) a retargeter into run directory ``out``; returns the final summary dict.

    Under ``torchrun`` it joins (or creates, and then destroys on the way out) the default process group: a gloo
    group left for interpreter shutdown to tear down can abort the process (SIGABRT) after training finished."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    owns_group = world > 1 and not dist.is_initialized()
    if owns_group:
        dist.init_process_group("nccl" if torch.cuda.is_available() else "gloo")
    try:
        return _train(load_task(task) if isinstance(task, str) else task, cfg, source_clips, target_clips, Path(out),
                      world=world, resume=resume, progress=progress, log=log)
    finally:
        if owns_group:
            dist.destroy_process_group()


def _train(task: TaskSpec, cfg: RetargetConfig, source_clips: list[MotionClip], target_clips: list[MotionClip],
           out: Path, *, world: int, resume: bool, progress: bool, log) -> dict:
    rank = dist.get_rank() if world > 1 else 0
    device = pick_device(cfg.train.device)
    if cfg.train.threads:
        torch.set_num_threads(cfg.train.threads)
    seed = cfg.train.seed
    torch.manual_seed(seed + rank)
    random.seed(seed + rank)
    np.random.seed(seed + rank)
    gen = torch.Generator().manual_seed(seed + rank)

    fps = {c.fps for c in source_clips + target_clips}
    if len(fps) != 1:
        raise XMorphError(f"clips have several frame rates {sorted(fps)} — resample them to one (xmorph motion "
                          "resample) before training")
    fps = fps.pop()
    ckpt = torch.load(out / "last.pt", weights_only=False) if resume and (out / "last.pt").exists() else None
    if ckpt is not None:  # the run's own settings, except how far to go
        steps, budget = cfg.train.steps, cfg.train.time_budget_s
        cfg = config_from_dict(ckpt["config"])
        cfg.train.steps, cfg.train.time_budget_s = steps, budget
    robots = {"source": task.source, "target": task.target}
    layouts = {s: feature_layout(robots[s], cfg.model) for s in robots}
    splits = {"source": _split(source_clips, task.source, cfg, seed), "target": _split(target_clips, task.target, cfg, seed)}
    if ckpt:
        stats_in = {s: FeatureStats(**ckpt["stats"][s]) for s in robots}
    else:
        stats_in = {s: fit_stats(splits[s][0], robots[s], layouts[s]) for s in robots}
        if cfg.train.yaw_norm == "shared":
            share_yaw_normalisation(stats_in, {s: robots[s].num_joints for s in robots}, cfg.loss.yaw_rate_scale)
        elif cfg.train.yaw_norm != "per_robot":
            raise XMorphError(f"train.yaw_norm={cfg.train.yaw_norm!r}: use 'shared' or 'per_robot'")
    data = {s: _prepare(*splits[s], layouts[s], cfg, stats_in[s]) for s in robots}
    train_w = {s: data[s][0].to(device) for s in data}
    val_w = {s: data[s][1].to(device) for s in data}
    stats = {s: data[s][2] for s in data}
    vmax = ckpt["vmax"] if ckpt else {
        "source": speed_percentile(data["source"][0], stats["source"], task.source.num_joints, cfg.loss.src_vmax_percentile),
        "target": speed_percentile(data["target"][0], stats["target"], task.target.num_joints, cfg.loss.dst_vmax_percentile)}

    net = RetargetNet(task, cfg.model)
    for s in stats:
        net.set_stats(s, stats[s])
    net.to(device)
    loss_fn = RetargetLoss(net, cfg.loss, fps, vmax).to(device)
    g_params, d_params = generator_parameters(net), list(net.discriminators.parameters())
    opt_g = torch.optim.Adam(g_params, lr=cfg.train.lr_g, betas=(0.9, 0.999))
    opt_d = torch.optim.Adam(d_params, lr=cfg.train.lr_d, betas=(0.9, 0.999))
    step, best = 0, float("inf")
    if ckpt is not None:
        net.load_state_dict(ckpt["net"])
        opt_g.load_state_dict(ckpt["opt_g"])
        opt_d.load_state_dict(ckpt["opt_d"])
        step, best = ckpt["step"], ckpt["best_val"]
        _set_rng_state(ckpt["rng"], gen)
    if world > 1:  # identical start on every rank
        for t in net.state_dict().values():
            dist.broadcast(t, 0)

    meta = {"task": task.name, "source": task.source.name, "target": task.target.name, "fps": fps, "vmax": vmax,
            "config": cfg.to_dict(), "stats": {s: {"mean": stats[s].mean, "std": stats[s].std,
                                                    "channel_names": stats[s].channel_names} for s in stats}}
    if rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        (out / "config.json").write_text(json.dumps({k: v for k, v in meta.items() if k != "stats"}, indent=1))
    run = None
    if rank == 0 and cfg.train.wandb != "off":
        import wandb

        run = wandb.init(project="xmorph-retarget", mode=cfg.train.wandb, dir=str(out), config=meta["config"],
                         name=out.name, resume="allow")

    def checkpoint(path: Path) -> None:
        _save({**meta, "net": net.state_dict(), "opt_g": opt_g.state_dict(), "opt_d": opt_d.state_dict(),
               "step": step, "best_val": best, "rng": _rng_state(gen)}, path)

    def record(row: dict) -> None:
        with open(out / "metrics.jsonl", "a") as f:
            f.write(json.dumps(row) + "\n")
        if run is not None:
            run.log(row, step=row["step"])
        if log is not None:
            log(row)

    def allreduce(params) -> None:
        if world > 1:
            for p in params:
                if p.grad is not None:
                    dist.all_reduce(p.grad)
                    p.grad /= world

    bar = None
    if progress and rank == 0:
        from tqdm import tqdm

        bar = tqdm(total=cfg.train.steps, initial=step, desc=f"retarget {task.name}", unit="step")
    B, t0, last = cfg.train.batch_size, time.perf_counter(), {}

    def out_of_time() -> bool:
        """``train.time_budget_s`` spent, by rank 0's clock (broadcast, so every rank stops on the same step)."""
        if not cfg.train.time_budget_s:
            return False
        flag = torch.tensor([float(time.perf_counter() - t0 > cfg.train.time_budget_s)], device=device)
        if world > 1:
            dist.broadcast(flag, 0)
        return bool(flag.item())

    net.train()
    stopped = False
    while step < cfg.train.steps and not stopped:
        idx = {s: torch.randint(len(train_w[s]), (B,), generator=gen) for s in train_w}
        td = TensorDict({(s, "features"): train_w[s][idx[s].to(device)] for s in train_w}, batch_size=[])
        losses = loss_fn(td)
        g = total_loss(losses)
        opt_g.zero_grad(set_to_none=True)
        g.backward()
        allreduce(g_params)
        if cfg.train.grad_clip:
            torch.nn.utils.clip_grad_norm_(g_params, cfg.train.grad_clip)
        opt_g.step()
        if cfg.loss.adv and step % cfg.train.disc_every == 0:
            d = loss_fn.discriminator_loss(td, losses)["loss_disc"]
            opt_d.zero_grad(set_to_none=True)
            d.backward()
            allreduce(d_params)
            opt_d.step()
            last["loss_disc"] = d.item()
        step += 1
        stopped = out_of_time()
        final = stopped or step == cfg.train.steps
        last.update({k: losses[k].item() for k in loss_fn.loss_keys}, loss_total=g.item())
        if bar is not None:
            bar.update(1)
            if step % cfg.train.log_every == 0:
                bar.set_postfix(loss=f"{last['loss_total']:.3f}")
        if rank != 0:
            continue
        if step % cfg.train.log_every == 0:
            record({"step": step, "time_s": time.perf_counter() - t0, **last})
        if step % cfg.train.val_every == 0 or final:
            metrics = validate(loss_fn, val_w, B)
            record({"step": step, **metrics})
            if metrics["val_total"] < best:
                best = metrics["val_total"]
                checkpoint(out / "best.pt")
        if step % cfg.train.ckpt_every == 0 or final:
            checkpoint(out / "last.pt")
    if bar is not None:
        bar.close()
    if run is not None:
        run.finish()
    summary = {"task": task.name, "steps": step, "best_val": best, "out": str(out), "last": last,
               "seconds": time.perf_counter() - t0, "stopped_by": "time_budget" if stopped else "steps"}
    if world > 1:
        dist.barrier()
    return summary
