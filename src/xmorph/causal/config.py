"""Causal retargeting student configuration: dataclasses whose defaults are the paper's Tables 7 and 8.

A recipe's ``causal:`` section maps onto :class:`CausalConfig` (sections ``model``, ``loss``, ``train``);
an unknown key is a :class:`~xmorph.errors.SpecError` naming the file, the dotted key and the valid keys.
Settings the tables do not give come from the authors' released student configs
(``runs/student_*/student_config.json``: dropout 0.1, 50 epochs, context noise 0.025 w.p. 0.8,
joint-limit threshold 0.9, clips sampled evenly).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

from xmorph.errors import SpecError
from xmorph.spec.config import apply_mapping


@dataclass
class ModelConfig:
    """Network sizes (Table 7)."""

    history: int = 24            # source frames per window (k): the GRU's warm-up in training (see recurrence)
    prev_outputs: int = 2        # previous student predictions fed back (ℓ)
    conv_channels: int = 128
    conv_kernel: int = 3
    dropout: float = 0.1
    gru_hidden: int = 256
    head_hidden: int = 256       # MLP head on [GRU state | previous outputs]
    target_height: bool = False  # add the root-height channel to the target features (paper: no)
    # "stream": the GRU state is carried across frames (O(1) per frame; training warms it up over ``history``
    # frames); "window": the GRU restarts on the last ``history`` frames every frame (O(k), the literal reading)
    recurrence: str = "stream"


@dataclass
class LossConfig:
    """Loss weights (Table 7) and the joint-limit threshold of the authors' student."""

    joint_imitation: float = 5.0
    root_motion: float = 1.0
    smoothness: float = 0.5
    joint_limits: float = 0.01
    joint_limit_threshold: float = 0.9   # penalty outside this central fraction of each joint range


@dataclass
class TrainConfig:
    """Optimisation (Table 7) and the autoregressive-context settings of the authors' student."""

    batch_size: int = 256
    epochs: int = 50
    steps: int = 0                 # optimiser steps; 0 = epochs × (training frames / (batch × rollout))
    time_budget_s: float = 0.0     # 0 = none; else stop after this many seconds of training (validated, saved)
    lr: float = 5e-4
    weight_decay: float = 1e-4
    rollout: int = 8               # consecutive frames per sample, fed with the student's own outputs
    prev_noise_std: float = 0.025  # noise on the fed-back context (normalised units)
    prev_noise_prob: float = 0.8   # probability a sample's context is noised
    grad_clip: float = 1.0         # 0 = off
    val_fraction: float = 0.1
    val_every: int = 200
    ckpt_every: int = 200
    log_every: int = 20
    seed: int = 0
    threads: int = 0               # torch intra-op threads; 0 = torch's default
    device: str = "auto"


RECURRENCES = ("stream", "window")
SECTIONS = {"model": ModelConfig, "loss": LossConfig, "train": TrainConfig}


@dataclass
class CausalConfig:
    model: ModelConfig = field(default_factory=ModelConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    train: TrainConfig = field(default_factory=TrainConfig)

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any] | None, file: str = "<recipe>", key: str = "causal") -> "CausalConfig":
        """Build from a recipe's ``causal:`` mapping (sections ``model``, ``loss``, ``train``)."""
        cfg = cls()
        if mapping is None:
            return cfg
        if not isinstance(mapping, dict):
            raise SpecError(file, key, f"expected a mapping, got {mapping!r}", f"valid: {', '.join(SECTIONS)}")
        for name, values in mapping.items():
            if name not in SECTIONS:
                raise SpecError(file, f"{key}.{name}", "unknown key", f"valid: {', '.join(SECTIONS)}")
            setattr(cfg, name, apply_mapping(getattr(cfg, name), values, file, f"{key}.{name}"))
        cfg.validate(file, key)
        return cfg

    def with_overrides(self, overrides: dict[str, Any], file: str = "<command line>") -> "CausalConfig":
        """A copy with ``{"train.steps": 10, ...}`` applied."""
        cfg = CausalConfig(**{n: replace(getattr(self, n)) for n in SECTIONS})
        for dotted, value in overrides.items():
            section, _, name = dotted.partition(".")
            if section not in SECTIONS:
                raise SpecError(file, dotted, "unknown section", f"valid: {', '.join(SECTIONS)}")
            setattr(cfg, section, apply_mapping(getattr(cfg, section), {name: value}, file, section))
        cfg.validate(file, "causal")
        return cfg

    def validate(self, file: str, key: str) -> None:
        m, t = self.model, self.train
        if m.history < m.conv_kernel + 1:
            raise SpecError(file, f"{key}.model.history", f"{m.history} frames is too short for kernel {m.conv_kernel}",
                            f"give history ≥ {m.conv_kernel + 1}")
        if m.recurrence not in RECURRENCES:
            raise SpecError(file, f"{key}.model.recurrence", f"unknown recurrence {m.recurrence!r}",
                            f"valid: {', '.join(RECURRENCES)}")
        if m.recurrence == "stream" and m.conv_kernel < 2:
            raise SpecError(file, f"{key}.model.conv_kernel", f"kernel {m.conv_kernel} with recurrence stream",
                            "give conv_kernel ≥ 2 (or recurrence: window)")
        for name in ("prev_outputs", "conv_channels", "gru_hidden", "head_hidden"):
            if getattr(m, name) < 1:
                raise SpecError(file, f"{key}.model.{name}", f"{getattr(m, name)} is not positive", "give ≥ 1")
        if t.batch_size < 1 or t.rollout < 1:
            raise SpecError(file, f"{key}.train", "batch_size and rollout must be ≥ 1")
        if t.time_budget_s < 0:
            raise SpecError(file, f"{key}.train.time_budget_s", f"must be ≥ 0, got {t.time_budget_s}",
                            "give the seconds of training to allow, or 0 for no limit")
        if not 0.0 <= t.prev_noise_prob <= 1.0:
            raise SpecError(file, f"{key}.train.prev_noise_prob", f"{t.prev_noise_prob} is not a probability")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "CausalConfig":
        """Inverse of :meth:`to_dict` (checkpoints)."""
        return cls(**{name: kind(**data.get(name, {})) for name, kind in SECTIONS.items()})
