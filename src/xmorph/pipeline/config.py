"""Recipe sections owned by the pipeline itself: ``library`` (motion data) and ``metrics``."""

from __future__ import annotations

from dataclasses import dataclass, field

from xmorph.errors import SpecError
from xmorph.spec.config import apply_mapping


@dataclass
class LibraryConfig:
    """Training motion: synthesized libraries of both robots (minutes of motion) plus imported source files.

    ``held_out``: the fraction of source clips (split by a hash of the clip name and ``seed``) that no stage
    trains on; the evaluation stages report on them."""

    source_minutes: float = 10.0
    target_minutes: float = 10.0
    seed: int = 0
    fps: float = 30.0
    source_files: list = field(default_factory=list)  # paths of G1 motion files (any importable format)
    held_out: float = 0.2

    @classmethod
    def from_mapping(cls, mapping, file: str = "<recipe>", key: str = "library") -> "LibraryConfig":
        cfg = apply_mapping(cls(), mapping, file, key)
        if not 0.0 <= cfg.held_out < 1.0:
            raise SpecError(file, f"{key}.held_out", f"must be a fraction in [0, 1), got {cfg.held_out}",
                            "e.g. held_out: 0.2 (the share of source clips no stage trains on)")
        return cfg


@dataclass
class MetricsConfig:
    """Evaluation settings of the report (on the library's held-out source clips: ``library.held_out``)."""

    randomised: bool = True          # evaluate_tracker: also run with the recipe's domain randomisation on

    @classmethod
    def from_mapping(cls, mapping, file: str = "<recipe>", key: str = "metrics") -> "MetricsConfig":
        return apply_mapping(cls(), mapping, file, key)
