"""xmorph: human motion → executable behaviour for non-humanoid legged robots.

Stages (one package each): ``spec`` (robot/task YAML), ``sim`` (MJCF composition and MuJoCo
models), ``kinematics`` (differentiable batched FK), ``viz`` (offscreen rendering).
"""

import os

# Headless rendering: MuJoCo reads MUJOCO_GL when it is first imported (egl works on a CPU-only machine).
os.environ.setdefault("MUJOCO_GL", "egl")

from xmorph.errors import SpecError, XMorphError  # noqa: E402

__all__ = ["SpecError", "XMorphError", "__version__"]
__version__ = "0.1.0"
