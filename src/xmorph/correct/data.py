"""Clips → padded TensorDict batches for the corrector, with the input's soft foot contact and, when the
source (e.g. G1) clips are known, the source contact gate."""

from __future__ import annotations

import torch
from tensordict import TensorDict

from xmorph.correct.config import ContactConfig
from xmorph.correct.losses import foot_speed, soft_contact
from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip


def _pad(x: torch.Tensor, length: int) -> torch.Tensor:
    """Pad [T, ...] to [length, ...] by repeating the last frame (keeps convs and differences tame)."""
    if x.shape[0] == length:
        return x
    return torch.cat([x, x[-1:].expand(length - x.shape[0], *x.shape[1:])], dim=0)


def point_heights(clip: MotionClip, spec, names: list[str]) -> tuple[torch.Tensor, torch.Tensor]:
    """Contact-surface heights [T, K] (m) and horizontal speeds [T, K] (m/s) of points ``names`` along ``clip``."""
    from xmorph.metrics.common import contact_offsets
    from xmorph.motion.fk import clip_points

    pos = clip_points(clip, spec, names, dtype=torch.float32)
    off = torch.as_tensor(contact_offsets(spec, names), dtype=torch.float32)
    return pos[..., 2] - off, foot_speed(pos.unsqueeze(0), clip.fps)[0]


def source_gate(source: MotionClip, source_spec, points: list[str], cfg: ContactConfig) -> torch.Tensor:
    """[T]: max over the source contact points of their soft contact (the authors' source time gate)."""
    h, u = point_heights(source, source_spec, points)
    return soft_contact(h.unsqueeze(0) - cfg.ground_height, u.unsqueeze(0), cfg)[0].max(dim=-1).values


def prepare_batch(clips: list[MotionClip], spec, cfg: ContactConfig | None = None,
                  gates: list[torch.Tensor | None] | None = None, feet: list[str] | None = None) -> TensorDict:
    """A TensorDict [B, T_max] of ``clips`` (one robot, one fps), padded by repeating the last frame.

    Keys: ``joint_pos``, ``root_pos``, ``root_quat`` (float32), ``mask`` (bool), ``contact`` [K] (soft contact
    of the input's ``feet`` — default all of ``spec.feet`` — no gradient; heights from the floor or, with
    ``contact_reference: lowest_foot``, from each frame's lowest foot) and, if every clip has one,
    ``source_gate``.
    """
    cfg = cfg or ContactConfig()
    if len({c.fps for c in clips}) > 1:
        raise XMorphError(f"clips have several frame rates {sorted({c.fps for c in clips})}: resample them to one "
                          "(`xmorph motion resample`)")
    length = max(c.num_frames for c in clips)
    rows = []
    for i, clip in enumerate(clips):
        clip.check_robot(spec)
        h, u = point_heights(clip, spec, list(feet or spec.feet))
        ground = h.min(dim=-1, keepdim=True).values if cfg.contact_reference == "lowest_foot" else cfg.ground_height
        contact = soft_contact((h - ground).unsqueeze(0), u.unsqueeze(0), cfg)[0]
        row = {"joint_pos": clip.joint_pos.float(), "root_pos": clip.root_pos.float(),
               "root_quat": clip.root_quat.float(), "contact": contact}
        gate = gates[i] if gates is not None else None
        if gate is not None:
            if gate.shape[0] != clip.num_frames:
                raise XMorphError(f"{clip.name}: source gate has {gate.shape[0]} frames, the clip {clip.num_frames}")
            row["source_gate"] = gate.float()
        rows.append(row)
    keys = ["joint_pos", "root_pos", "root_quat", "contact"]
    if all("source_gate" in r for r in rows):
        keys.append("source_gate")
    data = {k: torch.stack([_pad(r[k], length) for r in rows]) for k in keys}
    data["mask"] = torch.stack([torch.arange(length) < c.num_frames for c in clips])
    return TensorDict(data, batch_size=[len(clips), length])


def split_long(clip: MotionClip, max_frames: int) -> list[MotionClip]:
    """``clip`` cut into near-equal pieces of at most ``max_frames`` frames (0 = whole)."""
    if max_frames <= 0 or clip.num_frames <= max_frames:
        return [clip]
    pieces = -(-clip.num_frames // max_frames)
    bounds = torch.linspace(0, clip.num_frames, pieces + 1).round().long().tolist()
    return [clip.slice(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b - a >= 8]
