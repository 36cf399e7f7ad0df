"""Training sets from clips: fixed-length feature windows, per-robot normalisation, a split by clip.

A window set is a TensorDict [N, L] with ``features`` [N, L, C], ``clip`` [N, L] (index of the source
clip) and ``frame`` [N, L] (frame index within it), ready for a TorchRL replay buffer or a DataLoader.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import torch
from tensordict import TensorDict

from xmorph.motion.clip import MotionClip
from xmorph.motion.features import FeatureLayout, clip_to_features
from xmorph.spec.yaml_io import write_text_atomic


def windows(features: torch.Tensor, length: int = 64, stride: int = 20) -> torch.Tensor:
    """Windows [W, length, C] of ``features`` [T, C] starting every ``stride`` frames; W = 0 if T < length."""
    if features.shape[0] < length:
        return features.new_zeros((0, length, features.shape[1]))
    return features.unfold(0, length, stride).permute(0, 2, 1).contiguous()


def split_by_clip(names: list[str], val_fraction: float = 0.1, seed: int = 0) -> tuple[list[str], list[str]]:
    """(train, validation) clip names. Each clip's side depends only on its name and ``seed`` (a hash),
    so adding clips never moves the others; windows of one clip never land on both sides."""
    if not 0.0 <= val_fraction < 1.0:
        raise ValueError(f"val_fraction must be in [0, 1), got {val_fraction}")

    def score(name: str) -> float:
        digest = hashlib.sha256(f"{seed}:{name}".encode()).digest()
        return int.from_bytes(digest[:8], "big") / 2**64

    val = [n for n in names if score(n) < val_fraction]
    if val_fraction > 0 and not val and len(names) > 1:
        val = [min(names, key=score)]  # at least one validation clip when asked for a split
    train = [n for n in names if n not in val]
    return train, val


@dataclass
class FeatureStats:
    """Per-channel mean and std [C] of one robot's features (frame-weighted over its training clips)."""

    mean: torch.Tensor
    std: torch.Tensor
    channel_names: list[str]

    MIN_STD = 1e-3  # channels that never move (e.g. a locked joint) are scaled by this, not by ~0

    @classmethod
    def fit(cls, features: list[torch.Tensor], channel_names: list[str]) -> "FeatureStats":
        frames = torch.cat([f.double() for f in features], dim=0)
        return cls(frames.mean(0), frames.std(0).clamp(min=cls.MIN_STD), list(channel_names))

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        return ((x - self.mean.to(x)) / self.std.to(x))

    def denormalize(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.std.to(x) + self.mean.to(x)

    def save(self, path: str | Path) -> None:
        write_text_atomic(path, json.dumps({"mean": self.mean.tolist(), "std": self.std.tolist(),
                                            "channels": self.channel_names}, indent=1))

    @classmethod
    def load(cls, path: str | Path) -> "FeatureStats":
        data = json.loads(Path(path).read_text())
        return cls(torch.tensor(data["mean"], dtype=torch.float64), torch.tensor(data["std"], dtype=torch.float64),
                   data["channels"])


def window_set(clips: list[MotionClip], layout: FeatureLayout, length: int = 64, stride: int = 20,
               stats: FeatureStats | None = None) -> TensorDict:
    """All windows of ``clips`` (one robot, one fps) as a TensorDict [N, length]; normalised if ``stats``.

    Clips shorter than ``length`` contribute no window.
    """
    if len({c.fps for c in clips}) > 1 or len({c.robot for c in clips}) > 1:
        raise ValueError("window_set needs clips of one robot at one fps: resample them first")
    feats, clip_idx, frame_idx = [], [], []
    for i, clip in enumerate(clips):
        f = clip_to_features(clip, layout).float()
        if stats is not None:
            f = stats.normalize(f)
        w = windows(f, length, stride)
        feats.append(w)
        starts = torch.arange(w.shape[0]) * stride
        frame_idx.append(starts[:, None] + torch.arange(length)[None])
        clip_idx.append(torch.full((w.shape[0], length), i))
    features = torch.cat(feats) if feats else torch.zeros(0, length, layout.size)
    return TensorDict({"features": features, "clip": torch.cat(clip_idx) if clip_idx else torch.zeros(0, length),
                       "frame": torch.cat(frame_idx) if frame_idx else torch.zeros(0, length)},
                      batch_size=[features.shape[0], length])
