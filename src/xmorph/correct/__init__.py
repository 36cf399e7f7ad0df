"""Physics-aware corrector (paper §3.3): a non-causal temporal residual network over whole clips that removes
contact artifacts (skating, penetration, floating, jitter) from raw robot references, its losses (Table 9),
training, inference and a dynamic-feasibility report. See ``docs/corrector.md``.

The config loads eagerly (light); everything else loads on first use (torch, MuJoCo).
"""

from importlib import import_module

from xmorph.correct.config import ContactConfig, CorrectConfig, LossConfig, ModelConfig, TrainConfig

_LAZY = {
    "CorrectorNet": "model", "make_corrector": "model", "IN_KEYS": "model", "OUT_KEYS": "model",
    "CorrectorLoss": "losses", "LOSS_TERMS": "losses", "total_loss": "losses", "soft_contact": "losses",
    "prepare_batch": "data", "train_corrector": "train", "load_corrector": "train", "correct_clip": "train",
    "load_clip_dir": "train", "feasibility_report": "feasibility", "FeasibilityParams": "feasibility",
    "corrupt": "synthetic", "synthetic_set": "synthetic",
}

__all__ = ["ContactConfig", "CorrectConfig", "LossConfig", "ModelConfig", "TrainConfig", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(f"xmorph.correct.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'xmorph.correct' has no attribute {name!r}")
