"""Shared fixtures: the shipped robots and tasks, loaded once per session."""

import os
from pathlib import Path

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

REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "reference"


@pytest.fixture(scope="session")
def reference_motions():
    """``../shared/reference/motions`` (sample files of every import format); skips when absent."""
    path = REFERENCE / "motions"
    if not path.is_dir():
        pytest.skip("../shared/reference/motions is absent (a user's fresh clone has no ../shared)")
    return path


@pytest.fixture
def one_thread():
    """Run the test on 1 torch thread (small models on a 2-core machine: intra-op threads cost more than they save)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def load_benchmark(name: str):
    """The module of ``benchmarks/<name>.py`` (benchmarks are scripts, not a package)."""
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "benchmarks" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
