"""Teacher PPO: a 2-iteration smoke run (the same seed gives the same weights), resume, bench-env and the CLI wiring."""

import json

import pytest

from xmorph.errors import XMorphError
from xmorph.track.config import load_track_config

REFS = {"source": "synthetic", "clips_per_kind": 1, "held_out": 0.0}
TINY = {"env": {"num_envs": 8, "threads": 1}, "references": {**REFS, "clip_s": 3.0},
        "ppo": {"steps_per_env": 6, "hidden": [32, 32], "epochs": 1, "minibatches": 2, "save_every": 1}}


def test_ppo_two_iterations_and_resume(tmp_path):
    import torch

    from xmorph.track.ppo import train_teacher

    cfg = load_track_config("recipes/go2_locomotion.yaml", overrides=TINY)
    r = train_teacher(cfg, tmp_path, iterations=2, progress=False)
    assert r["iterations"] == 2
    rows = [json.loads(x) for x in (tmp_path / "history.jsonl").read_text().splitlines()]
    assert [row["iteration"] for row in rows] == [1, 2]
    assert all(row["prior"] <= 1.0 for row in rows)
    state = torch.load(tmp_path / "checkpoint.pt", weights_only=False)
    assert state["iteration"] == 2 and state["env"]["steps_done"] >= 12
    train_teacher(cfg, tmp_path / "again", iterations=2, progress=False)   # the same seed: the same weights
    again = torch.load(tmp_path / "again" / "checkpoint.pt", weights_only=False)
    assert all(torch.equal(v, again["actor"][k]) for k, v in state["actor"].items())
    r = train_teacher(cfg, tmp_path, iterations=3, resume=True, progress=False)
    assert r["iterations"] == 3
    assert len((tmp_path / "history.jsonl").read_text().splitlines()) == 3


def test_bench_env_small():
    from xmorph.track.bench import bench_env

    r = bench_env("recipes/go2_locomotion.yaml", num_envs=8, steps=3, repeats=1, threads=1, profile_terms=False)
    assert r["env_steps_per_s"] > 0 and r["raw_steps_per_s"] > 0 and 0 < r["ratio"] and 0 < r["ratio_same_targets"]
    assert r["prior"] == 0.0       # the env's targets are q0 + s·a, what the raw random loop writes
    with pytest.raises(XMorphError, match="--prior -1.0"):
        bench_env("recipes/go2_locomotion.yaml", num_envs=8, steps=3, repeats=1, threads=1, prior=-1.0)


def test_cli_wiring():
    from xmorph.cli import build_parser
    from xmorph.commands import track

    parser = build_parser()
    a = parser.parse_args(["bench", "env", "--robot", "go2", "--envs", "256", "--json"])
    assert a.func is track.cmd_bench_env and a.envs == 256
    a = parser.parse_args(["train", "tracker", "--stage", "teacher", "--recipe", "go2_locomotion", "--profile", "quick"])
    assert a.func is track.cmd_train_tracker and a.stage == "teacher"


def test_unknown_profile_is_a_spec_error():
    from xmorph.errors import SpecError

    with pytest.raises(SpecError, match="no profile 'fast'.*quick"):
        load_track_config("recipes/go2_locomotion.yaml", profile="fast")


def _multiprocess_run(tmp_path, start_method):
    from xmorph.track.ppo import train_teacher

    tiny = {**TINY, "ppo": {**TINY["ppo"], "collectors": 2, "start_method": start_method},
            "prior": {"schedule": "linear", "start": 1.0, "hold": 0, "iterations": 2}}
    r = train_teacher(load_track_config("recipes/go2_locomotion.yaml", overrides=tiny), tmp_path, iterations=2, progress=False)
    assert r["iterations"] == 2 and r["last"]["frames"] == 8 * 6       # 2 workers × 4 worlds × 6 steps
    rows = [json.loads(x) for x in (tmp_path / "history.jsonl").read_text().splitlines()]
    assert [row["prior"] for row in rows] == [1.0, 0.5]     # the workers' λ, not the idle main-process env's


def test_ppo_multiprocess_collectors_fork(tmp_path):
    """2 TorchRL collector worker processes (MultiSyncCollector, forked: they start in < 1 s)."""
    _multiprocess_run(tmp_path, "fork")


@pytest.mark.skipif(not __import__("os").environ.get("XMORPH_SLOW"), reason="spawned workers: ~50 s; XMORPH_SLOW=1")
def test_ppo_multiprocess_collectors_spawn(tmp_path):
    _multiprocess_run(tmp_path, "spawn")
