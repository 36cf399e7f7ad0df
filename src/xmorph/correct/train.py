"""Self-supervised training of the corrector on raw robot references, checkpoints, and inference.

The loop (one screen, :func:`train_corrector`): whole clips (optionally cut to ``max_frames``) in shuffled
batches of ``batch_size``, AdamW + cosine schedule, gradient clipping, a validation pass per epoch, and a
checkpoint after each epoch (``last.pt``; ``best.pt`` = lowest validation loss). ``resume=True`` continues
from ``last.pt`` with the optimiser, schedule and RNG states. ``metrics.jsonl`` holds one line per epoch.
"""

from __future__ import annotations

import json
import random
import time
from pathlib import Path
from typing import Callable

import numpy as np
import torch
from tensordict import TensorDict

from xmorph.correct.config import CorrectConfig
from xmorph.correct.data import prepare_batch, split_long
from xmorph.correct.losses import CorrectorLoss, total_loss
from xmorph.correct.model import make_corrector
from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip

CHECKPOINT_VERSION = 1


def load_clip_dir(path: str | Path, robot: str | None = None) -> list[MotionClip]:
    """Every xmorph ``.npz`` clip under ``path`` (recursively, sorted), optionally only ``robot``'s."""
    path = Path(path)
    if not path.is_dir():
        raise XMorphError(f"{path}: not a directory of clips (.npz written by xmorph)")
    clips = [MotionClip.load(f) for f in sorted(path.rglob("*.npz"))]
    if robot is not None:
        clips = [c for c in clips if c.robot == robot]
    if not clips:
        raise XMorphError(f"{path}: no xmorph .npz clips" + (f" of robot {robot!r}" if robot else ""))
    return clips


def _device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


def collate(rows: list[TensorDict]) -> TensorDict:
    """Pad per-clip TensorDicts [T_i] to [B, max T_i] by repeating their last frame (mask 0 there)."""
    length = max(r.batch_size[0] for r in rows)
    out = []
    for r in rows:
        extra = length - r.batch_size[0]
        if extra:
            tail = r[-1:].expand(extra).clone()
            tail["mask"] = torch.zeros(extra, dtype=torch.bool)
            r = torch.cat([r, tail], 0)
        out.append(r)
    return torch.stack(out, 0)


def train_corrector(clips: list[MotionClip], spec, cfg: CorrectConfig, out: str | Path, *, resume: bool = False,
                    gates: dict[str, torch.Tensor] | None = None, task: str = "", feet: list[str] | None = None,
                    progress: Callable[[dict], None] | None = None) -> dict:
    """Train on ``clips`` (raw references of ``spec``) and write checkpoints to ``out``; returns a summary.
    ``feet``: the points the contact terms act on (the task's target contacts; default all of ``spec.feet``)."""
    from xmorph.motion.dataset import split_by_clip

    tc, out = cfg.train, Path(out)
    out.mkdir(parents=True, exist_ok=True)
    random.seed(tc.seed), np.random.seed(tc.seed), torch.manual_seed(tc.seed)
    if tc.threads:
        torch.set_num_threads(tc.threads)
    device = _device(tc.device)
    fps = clips[0].fps
    if any(c.fps != fps for c in clips):
        raise XMorphError(f"clips have several frame rates {sorted({c.fps for c in clips})}: resample them to one")
    names = [c.name or f"clip{i}" for i, c in enumerate(clips)]
    if len(set(names)) != len(names):
        names = [f"{n}#{i}" for i, n in enumerate(names)]
    train_names, val_names = split_by_clip(names, tc.val_fraction if len(clips) > 1 else 0.0, tc.seed)
    rows: dict[str, list[TensorDict]] = {"train": [], "val": []}
    for name, clip in zip(names, clips):
        gate = (gates or {}).get(clip.name)
        side = "val" if name in val_names else "train"
        for piece_start, piece in _pieces(clip, tc.max_frames):
            g = None if gate is None else gate[piece_start:piece_start + piece.num_frames]
            rows[side].append(prepare_batch([piece], spec, cfg.contact, [g] if g is not None else None, feet)[0])
    model = make_corrector(spec, cfg.model, fps).to(device)
    loss_fn = CorrectorLoss(spec, cfg.loss, fps, cfg.contact, feet).to(device)
    opt = torch.optim.AdamW(model.parameters(), lr=tc.lr, weight_decay=tc.weight_decay)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(tc.epochs, 1))
    start_epoch, best, history = 0, float("inf"), []
    if resume and (out / "last.pt").exists():
        state = torch.load(out / "last.pt", map_location=device, weights_only=False)
        model.load_state_dict(state["model"]), opt.load_state_dict(state["optimizer"])
        sched.load_state_dict(state["scheduler"])
        start_epoch, best, history = state["epoch"], state["best_val"], state.get("history", [])
        torch.set_rng_state(state["rng"])
    meta = {"version": CHECKPOINT_VERSION, "robot": spec.name, "task": task, "feet": loss_fn.feet, "fps": fps,
            "config": cfg.to_dict(), "train_clips": train_names, "val_clips": val_names}
    t0 = time.perf_counter()
    for epoch in range(start_epoch, tc.epochs):
        model.train()
        order = torch.randperm(len(rows["train"])).tolist()
        sums: dict[str, float] = {}
        for b in range(0, len(order), tc.batch_size):
            batch = collate([rows["train"][i] for i in order[b:b + tc.batch_size]]).to(device)
            losses = loss_fn(model(batch))
            loss = total_loss(losses)
            opt.zero_grad()
            loss.backward()
            if tc.grad_clip > 0:
                torch.nn.utils.clip_grad_norm_(model.parameters(), tc.grad_clip)
            opt.step()
            for k, v in losses.items():
                if k.startswith("loss_"):
                    sums[k] = sums.get(k, 0.0) + float(v.detach()) / max(1, -(-len(order) // tc.batch_size))
        sched.step()
        val = evaluate_loss(model, loss_fn, rows["val"] or rows["train"], tc.batch_size, device)
        record = {"epoch": epoch + 1, "train": sum(sums.values()), "val": val["total"], "lr": sched.get_last_lr()[0],
                  "elapsed_s": time.perf_counter() - t0, **{f"train_{k}": v for k, v in sums.items()}}
        history.append(record)
        state = {**meta, "model": model.state_dict(), "optimizer": opt.state_dict(), "scheduler": sched.state_dict(),
                 "epoch": epoch + 1, "best_val": min(best, val["total"]), "history": history,
                 "rng": torch.get_rng_state()}
        _atomic_save(state, out / "last.pt")
        if val["total"] < best:
            best = val["total"]
            _atomic_save(state, out / "best.pt")
        with open(out / "metrics.jsonl", "a") as f:
            f.write(json.dumps(record) + "\n")
        if progress and ((epoch + 1) % max(tc.log_every, 1) == 0 or epoch + 1 == tc.epochs):
            progress(record)
        if tc.time_budget_s and time.perf_counter() - t0 > tc.time_budget_s:
            break
    summary = {"out": str(out), "epochs": history[-1]["epoch"] if history else start_epoch, "best_val": best,
               "train_seconds": time.perf_counter() - t0, "train_pieces": len(rows["train"]),
               "val_pieces": len(rows["val"]), "last": history[-1] if history else None}
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def _pieces(clip: MotionClip, max_frames: int):
    start = 0
    for piece in split_long(clip, max_frames):
        yield start, piece
        start += piece.num_frames


def _atomic_save(obj, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(obj, tmp)
    tmp.replace(path)


@torch.no_grad()
def evaluate_loss(model, loss_fn, rows: list[TensorDict], batch_size: int, device) -> dict[str, float]:
    """Mean weighted loss terms over ``rows`` (eval mode), plus ``total``."""
    model.eval()
    sums: dict[str, float] = {}
    batches = list(range(0, len(rows), batch_size))
    for b in batches:
        losses = loss_fn(model(collate(rows[b:b + batch_size]).to(device)))
        for k, v in losses.items():
            if k.startswith("loss_"):
                sums[k] = sums.get(k, 0.0) + float(v) / len(batches)
    sums["total"] = sum(sums.values())
    return sums


# ---------------------------------------------------------------------------------------------- inference
def load_corrector(checkpoint: str | Path, spec=None, device: str = "cpu"):
    """(module, meta) from a checkpoint file or run directory (``best.pt``, else ``last.pt``)."""
    path = Path(checkpoint)
    if path.is_dir():
        path = path / "best.pt" if (path / "best.pt").exists() else path / "last.pt"
    if not path.exists():
        raise XMorphError(f"{checkpoint}: no corrector checkpoint (best.pt / last.pt) — train one with "
                          "`xmorph train correct`")
    state = torch.load(path, map_location=device, weights_only=False)
    if spec is None:
        from xmorph.spec import load_robot

        spec = load_robot(state["robot"])
    cfg = CorrectConfig.from_dict(state["config"])
    model = make_corrector(spec, cfg.model, state["fps"])
    model.load_state_dict(state["model"])
    model.eval()
    return model, {k: v for k, v in state.items() if k not in ("model", "optimizer", "scheduler", "rng")}


@torch.no_grad()
def correct_clip(checkpoint, clip: MotionClip, spec=None, restep=None) -> MotionClip:
    """The corrected ``clip``. ``checkpoint``: a path (file or run directory) or a ``(module, meta)`` pair.

    A clip at another frame rate is resampled to the corrector's, corrected, and resampled back. With
    ``restep`` (a :class:`~xmorph.correct.restep.RestepConfig`, the recipe's ``restep:`` section) enabled, the
    corrected clip's legs are then re-stepped (:func:`~xmorph.correct.restep.restep_clip`), as the pipeline's
    ``correct`` stage does.
    """
    from xmorph.motion.resample import resample

    model, meta = load_corrector(checkpoint, spec) if isinstance(checkpoint, (str, Path)) else checkpoint
    if clip.robot != meta["robot"]:
        raise XMorphError(f"{clip.name}: a {clip.robot!r} clip, but the corrector was trained for {meta['robot']!r}")
    work = clip if abs(clip.fps - meta["fps"]) < 1e-9 else resample(clip, meta["fps"])
    td = TensorDict({"joint_pos": work.joint_pos.float()[None], "root_pos": work.root_pos.float()[None],
                     "root_quat": work.root_quat.float()[None],
                     "mask": torch.ones(1, work.num_frames, dtype=torch.bool)}, batch_size=[1, work.num_frames])
    out = model(td)
    fixed = MotionClip.from_arrays(out["corrected", "joint_pos"][0].double(), out["corrected", "root_pos"][0].double(),
                                   out["corrected", "root_quat"][0].double(), robot=clip.robot,
                                   joint_names=clip.joint_names, fps=work.fps, name=clip.name,
                                   meta={**clip.meta, "corrected": True}, renormalise=True)
    fixed = fixed if work is clip else resample(fixed, clip.fps)
    if restep is not None and restep.enabled:
        from xmorph.correct.restep import restep_clip
        from xmorph.spec import load_robot

        fixed = restep_clip(fixed, spec or load_robot(meta["robot"]), restep)
    return fixed
