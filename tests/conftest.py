"""Shared fixtures: the shipped robots and tasks, loaded once per session."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("WANDB_MODE", "offline")

import pytest  # noqa: E402

ROBOTS = ["g1", "go2", "yuna", "b2", "z1", "b2_z1"]
TASKS = ["go2_locomotion", "go2_locomanip", "yuna_locomotion", "yuna_locomanip", "b2_z1_locomotion",
         "b2_z1_locomanip"]


@pytest.fixture(scope="session", params=ROBOTS)
def robot(request):
    from xmorph.spec import load_robot

    return load_robot(request.param)
