"""Offline retargeter (paper §3.2, Appendix B): PAN-style body-part network, losses, trainer, inference."""

from xmorph.retarget.config import RetargetConfig, build_config
from xmorph.retarget.modules import RetargetNet

__all__ = ["RetargetConfig", "RetargetNet", "build_config"]
