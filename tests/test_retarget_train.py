"""Retargeter training (2-step smoke, resume, seed) and inference on whole clips, plus the CLI wiring."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from retarget_helpers import clip_set, synthetic_clip, tiny_config
from xmorph.commands import retarget as cmd
from xmorph.motion.clip import MotionClip
from xmorph.motion.features import clip_to_features
from xmorph.retarget.infer import load_checkpoint, retarget_clip, retarget_clips
from xmorph.retarget.train import train
from xmorph.spec.task import load_task


@pytest.fixture(scope="module")
def task():
    return load_task("go2_locomotion")


@pytest.fixture(scope="module")
def data(task):
    return clip_set(task.source), clip_set(task.target)


@pytest.fixture(scope="module")
def run(task, data, tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    summary = train(task, tiny_config(), *data, out, progress=False)
    return out, summary


def _weights(path):
    return torch.load(path, weights_only=False)["net"]


def test_two_step_smoke(run):
    out, summary = run
    assert summary["steps"] == 2
    assert {p.name for p in out.iterdir()} >= {"last.pt", "best.pt", "metrics.jsonl", "config.json"}
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert any("val_total" in r for r in rows) and all(torch.isfinite(torch.tensor(r["step"])) for r in rows)
    assert all(v == v for v in summary["last"].values())  # no NaN


def test_seed_and_resume_are_deterministic(task, data, run, tmp_path):
    out, _ = run
    again = tmp_path / "again"
    train(task, tiny_config(), *data, again, progress=False)
    a, b = _weights(out / "last.pt"), _weights(again / "last.pt")
    assert all(torch.equal(a[k], b[k]) for k in a)
    # stop after one step, resume to two: same weights as the uninterrupted run
    killed = tmp_path / "killed"
    cfg = tiny_config()
    cfg.train.steps = 1
    train(task, cfg, *data, killed, progress=False)
    train(task, tiny_config(), *data, killed, resume=True, progress=False)
    c = _weights(killed / "last.pt")
    assert all(torch.allclose(a[k], c[k]) for k in a)
    other = tmp_path / "other"
    train(task, tiny_config(seed=1), *data, other, progress=False)
    d = _weights(other / "last.pt")
    assert any(not torch.equal(a[k], d[k]) for k in a if k.startswith("encoders"))



def test_time_budget_stops_validates_and_saves(task, data, tmp_path):
    """A spent ``train.time_budget_s`` ends training after the step that spent it, validated and checkpointed."""
    cfg = tiny_config()
    cfg.train.steps, cfg.train.val_every, cfg.train.ckpt_every, cfg.train.time_budget_s = 50, 100, 100, 1e-9
    summary = train(task, cfg, *data, tmp_path, progress=False)
    assert summary["steps"] == 1 and summary["stopped_by"] == "time_budget"
    assert torch.load(tmp_path / "last.pt", weights_only=False)["step"] == 1 and (tmp_path / "best.pt").is_file()
    rows = [json.loads(line) for line in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    assert any(r["step"] == 1 and "val_total" in r for r in rows)

def test_inference_whole_clips(task, run):
    out, _ = run
    clip = synthetic_clip(task.source, frames=101, speed=0.6, name="odd")
    res = retarget_clip(out, clip)
    assert res.robot == "go2" and res.num_frames == 101 and res.joint_names == task.target.joint_names
    assert not res.limit_violations(task.target)
    assert abs(float(res.root_pos[0, 2]) - task.target.nominal_base_height) < 1e-6
    net, meta = load_checkpoint(out)
    many = retarget_clips(net, [clip, clip.slice(0, 37)], batch_size=2, fps=meta["fps"])
    assert [c.num_frames for c in many] == [101, 37]
    assert torch.allclose(many[0].joint_pos[:30], res.joint_pos[:30], atol=1e-5)
    back = retarget_clips(net, [res], src="target", dst="source")[0]
    assert back.robot == "g1" and back.num_frames == 101


def test_cli(task, data, tmp_path):
    for i, c in enumerate(data[0] + data[1]):
        c.save(tmp_path / "clips" / f"{c.robot}_{i}.npz")
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    train_sub = sub.add_parser("train").add_subparsers(dest="what")
    cmd.add_train_retarget(train_sub)
    cmd.register(sub)
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text("retarget:\n  model: {token_dim: 8, ff_dim: 16, latent_dim: 8, skeleton_dim: 8, kernel_size: 5,"
                      " dis_hidden: 8, dis_layers: 2, dis_kernel_size: 5}\n"
                      "  train: {batch_size: 4, window: 16, stride: 8, threads: 1}\n")
    args = parser.parse_args(["train", "retarget", "--task", "go2_locomotion", "--data", str(tmp_path / "clips"),
                              "--out", str(tmp_path / "run"), "--recipe", str(recipe), "--steps", "1", "--json"])
    assert args.func(args) == 0
    args = parser.parse_args(["retarget", "--checkpoint", str(tmp_path / "run"), "--in",
                              str(tmp_path / "clips" / "g1_0.npz"), "--out", str(tmp_path / "out"), "--json"])
    assert args.func(args) == 0
    assert (tmp_path / "out" / f"{data[0][0].name}.npz").exists()


DDP_SCRIPT = """
import os, sys
sys.path.insert(0, {tests!r})
import torch
from retarget_helpers import clip_set, tiny_config
from xmorph.retarget.train import train
from xmorph.spec.task import load_task
task = load_task("go2_locomotion")
train(task, tiny_config(), clip_set(task.source), clip_set(task.target), {out!r}, progress=False)
"""


@pytest.mark.skipif(os.environ.get("XMORPH_TEST_DDP", "1") == "0", reason="XMORPH_TEST_DDP=0")
def test_ddp_gloo_two_processes(tmp_path, run):
    """torchrun with 2 CPU processes (gloo): same result layout, weights averaged across ranks."""
    script = tmp_path / "ddp.py"
    script.write_text(DDP_SCRIPT.format(tests=str(Path(__file__).parent), out=str(tmp_path / "ddp")))
    torchrun = Path(sys.executable).parent / "torchrun"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    logs = tmp_path / "logs"  # each rank's stderr in its own file, so a failure names the rank's own error
    done = subprocess.run([str(torchrun), "--standalone", "--nproc_per_node", "2", "--log-dir", str(logs),
                           "--redirects", "2", str(script)], env=env, capture_output=True, text=True, timeout=120)
    rank_errors = "\n".join(f"--- {f.relative_to(logs)}:\n{f.read_text()[-1500:]}" for f in sorted(logs.rglob("stderr.log")))
    assert done.returncode == 0, f"{done.stderr[-1000:]}\n{rank_errors}"
    ddp, single = _weights(tmp_path / "ddp" / "last.pt"), _weights(run[0] / "last.pt")
    assert set(ddp) == set(single)
    assert all(torch.isfinite(v).all() for k, v in ddp.items() if v.is_floating_point() and not k.endswith(".mask"))


def test_shared_yaw_normalisation(task, run):
    """Both robots' yaw-rate channel: mean 0 and one std (the larger of the two), so turning transfers 1:1."""
    from xmorph.motion.dataset import FeatureStats
    from xmorph.retarget.train import share_yaw_normalisation

    ns, nt = task.source.num_joints, task.target.num_joints
    stats = {"source": FeatureStats(torch.ones(ns + 4), torch.full((ns + 4,), 2.0), []),
             "target": FeatureStats(torch.ones(nt + 4), torch.full((nt + 4,), 0.5), [])}
    share_yaw_normalisation(stats, {"source": ns, "target": nt}, scale=0.5)
    assert stats["target"].std[nt + 3] == 1.0 and stats["source"].std[ns + 3] == 2.0  # 0.5 × 2 = 1 > 0.5
    assert stats["source"].mean[ns + 3] == 0.0 and stats["target"].mean[nt + 3] == 0.0
    assert stats["source"].std[ns] == 2.0 and stats["target"].mean[0] == 1.0  # other channels untouched
    net, _ = load_checkpoint(run[0])  # the trained checkpoint carries the shared statistics
    assert float(net.std_source[ns + 3]) == pytest.approx(float(net.std_target[nt + 3]))
    assert float(net.mean_source[ns + 3]) == 0.0 == float(net.mean_target[nt + 3])


def test_inference_height_does_not_drift(task, run):
    """Over a long clip the integrated root height stays near the nominal height (leaky integration)."""
    clip = synthetic_clip(task.source, frames=1800, speed=0.6, name="long")
    nominal = task.target.nominal_base_height
    res = retarget_clip(run[0], clip)
    assert float((res.root_pos[:, 2] - nominal).abs().max()) < 0.1
    plain = retarget_clip(run[0], clip, height_leak_s=0.0)
    assert torch.allclose(plain.root_pos[:, :2], res.root_pos[:, :2]) and torch.equal(plain.joint_pos, res.joint_pos)


def test_root_height_channel_train_and_infer(task, data, tmp_path):
    """A retargeter with model.root_height trains, logs corr_z and writes the predicted height as the root z
    (no leaky integration), so a crouching source can lower the target."""
    crouch = []
    for c in data[0]:  # the source bobs down to 10 % below its nominal height
        pos = c.root_pos.double().clone()
        pos[:, 2] = task.source.nominal_base_height * (1 - 0.05 * (1 - torch.cos(0.2 * torch.arange(c.num_frames))))
        crouch.append(MotionClip.from_arrays(c.joint_pos, pos, c.root_quat, robot=c.robot, joint_names=c.joint_names,
                                             fps=c.fps, name=c.name))
    cfg = tiny_config()
    cfg.model.root_height = True
    train(task, cfg, crouch, data[1], tmp_path / "run", progress=False)
    rows = [json.loads(line) for line in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    assert any("corr_z" in r for r in rows) and any(r.get("loss_retar_height", 0) > 0 for r in rows)
    net, meta = load_checkpoint(tmp_path / "run")
    clip = crouch[0]
    res = retarget_clip(net, clip, fps=meta["fps"])
    x = net.normalize("source", clip_to_features(clip, net.feature_layout("source")).float())[None]
    with torch.no_grad():
        z = net.denormalize("target", net.retarget(x))[0, :, task.target.num_joints + 4]
    assert torch.allclose(res.root_pos[:, 2].float(), z, atol=1e-5)
    assert torch.equal(retarget_clip(net, clip, fps=meta["fps"], height_leak_s=0.0).root_pos, res.root_pos)


def test_quick_profile_scales_physics_weights():
    from xmorph.retarget.config import build_config

    quick, full = build_config({}, task="b2_z1_locomanip", profile="quick"), build_config({}, task="b2_z1_locomanip")
    assert (quick.loss.grounding, quick.loss.skating) == (10 * full.loss.grounding, 5 * full.loss.skating)
    assert quick.loss.joint_limits == pytest.approx(100 * full.loss.joint_limits)
    assert build_config({"loss": {"grounding": 3.0}}, task="go2_locomotion", profile="quick").loss.grounding == 3.0
