"""The causal retargeting student (paper §3.5): model, losses, training on paired clips."""

from xmorph.causal.config import CausalConfig, LossConfig, ModelConfig, TrainConfig
from xmorph.causal.losses import CausalLoss, joint_imitation_loss, joint_limit_loss, root_motion_loss, smoothness_loss
from xmorph.causal.model import CausalStudent, CausalStudentNet, advance, build_student

__all__ = ["CausalConfig", "ModelConfig", "LossConfig", "TrainConfig", "CausalLoss", "CausalStudent",
           "CausalStudentNet", "advance", "build_student", "joint_imitation_loss", "root_motion_loss",
           "smoothness_loss", "joint_limit_loss"]
