"""Motion data: MotionClip, network features and root integration, resampling, datasets, file formats."""

from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.features import FeatureLayout, clip_to_features, features_to_clip, integrate_root
from xmorph.motion.resample import resample

__all__ = ["FeatureLayout", "MotionClip", "MotionError", "clip_to_features", "features_to_clip", "integrate_root",
           "resample"]
