"""Synthetic clips and tiny configs for the retargeter tests (no data files needed)."""

from __future__ import annotations

import math

import torch

from xmorph.motion.clip import MotionClip
from xmorph.motion.rotations import quat_from_euler_zyx
from xmorph.retarget.config import build_config


def synthetic_clip(robot, frames: int = 80, speed: float = 0.5, yaw_rate: float = 0.2, fps: float = 30.0,
                   phase: float = 0.0, name: str = "") -> MotionClip:
    """A gait-like clip: joints oscillate around the default pose inside 60 % of the range, the root walks
    forward at ``speed`` (m/s) while turning at ``yaw_rate`` (rad/s) at the nominal base height."""
    t = torch.arange(frames, dtype=torch.float64) / fps
    lo, hi = (torch.as_tensor(robot.joint_limits[:, i], dtype=torch.float64) for i in (0, 1))
    mid = torch.as_tensor(robot.default_pose, dtype=torch.float64).clamp(lo + 0.3 * (hi - lo), hi - 0.3 * (hi - lo))
    amp = 0.15 * (hi - lo).clamp(max=2.0)
    k = torch.arange(robot.num_joints, dtype=torch.float64)
    q = mid + amp * torch.sin(2 * math.pi * 1.5 * t[:, None] + k * 0.7 + phase)
    yaw = yaw_rate * t
    pos = torch.zeros(frames, 3, dtype=torch.float64)
    pos[1:, 0] = torch.cumsum(speed * torch.cos(yaw[:-1]) / fps, 0)
    pos[1:, 1] = torch.cumsum(speed * torch.sin(yaw[:-1]) / fps, 0)
    pos[:, 2] = robot.nominal_base_height
    quat = quat_from_euler_zyx(torch.stack([yaw, torch.zeros_like(yaw), torch.zeros_like(yaw)], -1))
    return MotionClip.from_arrays(q, pos, quat, robot=robot.name, joint_names=robot.joint_names, fps=fps,
                                  name=name or f"{robot.name}_{speed:.2f}_{yaw_rate:.2f}_{phase:.1f}")


def clip_set(robot, count: int = 6, frames: int = 80) -> list[MotionClip]:
    return [synthetic_clip(robot, frames, speed=0.2 + 0.2 * i, yaw_rate=0.3 * ((i % 3) - 1), phase=0.5 * i)
            for i in range(count)]


def tiny_config(task: str = "go2_locomotion", **train):
    """A model small enough for tests on 2 cores."""
    return build_config({"model": dict(token_dim=8, ff_dim=16, latent_dim=8, skeleton_dim=8, kernel_size=5,
                                       dis_hidden=8, dis_layers=2, dis_kernel_size=5),
                         "train": dict(batch_size=4, window=16, stride=8, steps=2, val_every=2, ckpt_every=1,
                                       log_every=1, threads=1, device="cpu", **train)}, task=task)
