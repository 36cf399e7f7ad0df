"""Downstream tasks: scene composition and placement, task terms on hand-made states, config errors, and a
2-iteration smoke run of ``xmorph train task`` / ``xmorph eval task``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest
import torch

from xmorph.correct.restep import RestepConfig
from xmorph.downstream import terms as DT
from xmorph.downstream.config import downstream_config, load_downstream
from xmorph.downstream.env import TaskEnv, TaskState
from xmorph.downstream.train import reference_clips
from xmorph.errors import SpecError
from xmorph.spec import load_robot
from xmorph.track import terms as T
from xmorph.track.config import load_track_config

ROOT = Path(__file__).resolve().parents[1]


def _env(recipe: str, n: int = 6) -> TaskEnv:
    task, _ = load_downstream(recipe, "smoke")
    cfg = load_track_config(recipe, "smoke")
    return TaskEnv(cfg, task, clips=reference_clips(task, load_robot(cfg.robot)), num_envs=n, seed=3)


@pytest.mark.parametrize("recipe,kind", [("yuna_door", mujoco.mjtJoint.mjJNT_HINGE), ("go2_push", mujoco.mjtJoint.mjJNT_FREE)])
def test_scene_object_and_placement_ranges(recipe, kind):
    env = _env(recipe)
    m, task = env.model, env.task
    assert int(m.jnt_type[m.joint("xm_object_joint").id]) == int(kind)
    lo = np.array([task.scene.pos["x"][0], task.scene.pos["y"][0]])
    hi = np.array([task.scene.pos["x"][1], task.scene.pos["y"][1]])
    for _ in range(2):                                     # placements at two resets differ, all within the ranges
        env.reset()
        xy = env.placement.origin.copy()
        assert ((xy >= lo - 1e-9) & (xy <= hi + 1e-9)).all()
        assert len(np.unique(xy[:, 0].round(6))) == env.N
        if kind == mujoco.mjtJoint.mjJNT_FREE:
            np.testing.assert_allclose(env._qpos[:, env.placement.qadr:env.placement.qadr + 2], xy)
        else:                                              # door: the mocap frame, the leaf closed
            np.testing.assert_allclose(env.batch.bind("mocap_pos")[:, env.placement.mocap, :2], xy)
            assert np.all(env._qpos[:, env.placement.qadr] == 0)
    # the target site moved with the object: its world x follows the placement
    x_target = env.task_s.target_w[:, 0].numpy()
    assert np.corrcoef(x_target, xy[:, 0])[0, 1] > 0.99
    assert float(env.task_s.progress.abs().max()) < 1e-3


def _fake_env(progress, target, limb, contact, success_goal=0.2, yaw=0.0):
    c, s = math.cos(yaw), math.sin(yaw)
    rot = torch.tensor([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).expand(len(progress), 3, 3)
    ts = TaskState(progress=torch.tensor(progress), target_w=torch.tensor(target), limb_w=torch.tensor(limb),
                   contact=torch.tensor(contact), success=torch.tensor(progress) >= success_goal)
    return SimpleNamespace(task_s=ts, task=SimpleNamespace(success=success_goal),
                           s=SimpleNamespace(root_pos=torch.zeros(len(progress), 3), root_rot=rot))


def test_task_terms_on_hand_made_states():
    env = _fake_env([0.0, 0.1, 0.5], [[1.0, 0.0, 0.1]] * 3, [[1.0, 0.0, 0.1], [0.9, 0.0, 0.1], [0.0, 0.0, 0.1]],
                    [False, True, True])
    np.testing.assert_allclose(T.REWARDS["task_progress"](env), [0.0, 0.5, 1.0])        # clamped at the goal
    reach = T.REWARDS["limb_reach"](env, sigma=0.1)
    assert reach[0] == pytest.approx(1.0) and reach[1] == pytest.approx(math.exp(-1.0), rel=1e-5) and reach[2] < 1e-6
    assert T.REWARDS["limb_contact"](env).tolist() == [0.0, 1.0, 1.0]
    assert T.TERMINATIONS["task_success"](env).tolist() == [False, False, True]
    np.testing.assert_allclose(T.OBSERVATIONS["object_progress"](env).squeeze(-1), [0.0, 0.5, 2.5])
    # base frame: a robot yawed +90° sees a target at world +x on its right (−y)
    rotated = _fake_env([0.0], [[1.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]], [False], yaw=math.pi / 2)
    np.testing.assert_allclose(DT.object_target_pos(rotated)[0], [0.0, -1.0, 0.0], atol=1e-6)
    with pytest.raises(Exception, match="task env"):
        T.REWARDS["task_progress"](SimpleNamespace())


def test_config_errors_name_the_key():
    with pytest.raises(SpecError, match="downstream.scene.object"):
        downstream_config({"limb": "FR_tip", "success": 0.2, "scene": {"object": "window"}})
    with pytest.raises(SpecError, match="downstream.scene.pos.x"):
        downstream_config({"limb": "FR_tip", "success": 0.2, "scene": {"pos": {"x": [1.0, 0.5]}}})
    with pytest.raises(SpecError, match="downstream.priors.magic"):
        downstream_config({"limb": "FR_tip", "success": 0.2, "priors": {"magic": {}}})


def test_success_needs_the_limb_and_shaping_fades():
    env = _env("yuna_door", 4)
    env._qpos[:, env.placement.qadr] = 0.5                 # door open without the limb's touch: no success
    env._read_state(None)
    assert not bool(env.task_s.success.any())
    env.ep_contact[:] = True
    env._read_state(None)
    assert bool(env.task_s.success.all())
    env._shaping_iterations = 10
    env.steps_done = 0
    assert env.shaping_scale() == 1.0
    env.steps_done = 5 * env.cfg.ppo.steps_per_env
    assert env.shaping_scale() == pytest.approx(0.5)


def test_train_and_eval_task_smoke(tmp_path, capsys):
    from xmorph.cli import main

    out = tmp_path / "runs"
    assert main(["train", "task", "--recipe", "yuna_door", "--profile", "smoke", "--prior", "shaping", "--seeds", "1",
                 "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    run = out / "shaping" / "seed0"
    rows = [json.loads(line) for line in (run / "history.jsonl").read_text().splitlines()]
    assert len(rows) == 2 and rows[-1]["env_steps"] == 2 * 8 * 24
    assert {"success_rate", "task_reward_per_step", "progress"} <= set(rows[0])
    record = json.loads((run / "run.json").read_text())
    assert record["prior"] == "shaping" and record["reference"] == "synth:reach"
    assert 0.0 <= record["eval"]["success_rate"] <= 1.0
    assert main(["eval", "task", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["variants"]["shaping"]["seeds"] == [0]
    assert (out / "curves.png").stat().st_size > 0
    assert main(["eval", "task", str(out), "--reevaluate", "--json"]) == 0         # rewrites run.json in place
    capsys.readouterr()
    again = json.loads((run / "run.json").read_text())
    assert set(again) == set(record) and again["eval"]["worlds"] == record["eval"]["worlds"]
    assert sorted(p.name for p in run.iterdir() if "tmp" in p.name) == []


def test_reference_clips_start_at_the_scene_origin(tmp_path):
    import math

    import torch

    from xmorph.downstream.train import start_at_origin
    from xmorph.motion.synth import synthesize
    from xmorph.spec import load_robot
    from xmorph.track import quat

    clip = synthesize(load_robot("go2"), "walk", seconds=2.0, seed=0).clip
    yaw = torch.tensor([0.0, 0.0, math.sin(0.6), math.cos(0.6)])[[3, 0, 1, 2]]     # 1.2 rad about z
    clip.data["root_quat"] = quat.mul(yaw.expand(clip.num_frames, 4).to(clip.root_quat.dtype), clip.root_quat)
    clip.data["root_pos"] = quat.rotate(yaw.expand(clip.num_frames, 4).to(clip.root_pos.dtype), clip.root_pos)
    clip.data["root_pos"] += torch.tensor([2.0, -1.0, 0.0], dtype=clip.root_pos.dtype)
    moved = start_at_origin(clip)
    assert torch.allclose(moved.root_pos[0, :2], torch.zeros(2, dtype=moved.root_pos.dtype), atol=1e-6)
    assert abs(float(quat.yaw(moved.root_quat[:1]))) < 1e-6
    assert torch.allclose(moved.root_pos[:, 2], clip.root_pos[:, 2])             # heights untouched
    step = lambda c: (c.root_pos[1:, :2] - c.root_pos[:-1, :2]).norm(dim=-1)  # noqa: E731  rigid: same speeds
    assert torch.allclose(step(moved), step(clip), atol=1e-6) and torch.equal(moved.joint_pos, clip.joint_pos)


def test_hold_success_needs_the_goal_held_with_the_limb_on_it():
    env = _env("yuna_door", 4)
    env.task.hold_s = 3 * env.control_dt                   # three control steps
    touch = env.placement.sensor_adr
    env._t = {**env._t, "sensordata": env._t["sensordata"].clone()}        # a writable copy of the sensor output

    def step(open_rad, contact):
        env._qpos[:, env.placement.qadr] = open_rad
        env._t["sensordata"][:, touch] = 1.0 if contact else 0.0
        env._read_state(None)
        return env.task_s.success.clone()

    assert not step(0.5, True).any() and not step(0.5, True).any()
    assert step(0.5, True).all()                           # the third step held: success
    assert not step(0.5, False).any()                      # the limb let go: the count restarts
    assert not step(0.05, True).any()                      # touching a door that swung shut is not holding it
    assert not step(0.5, True).any() and not step(0.5, True).any() and step(0.5, True).all()
    env._place(np.array([1]))                              # a reset restarts that world's count only
    assert env.held.tolist() == [3, 0, 3, 3]


def test_door_spring_and_config_errors(tmp_path):
    task, _ = load_downstream("yuna_door", "smoke")
    task.scene.door.stiffness = 2.5
    cfg = load_track_config("yuna_door", "smoke")
    env = TaskEnv(cfg, task, clips=reference_clips(task, load_robot(cfg.robot)), num_envs=2, seed=0)
    j = env.model.joint("xm_object_joint").id
    assert env.model.jnt_stiffness[j] == pytest.approx(2.5) and env.model.qpos_spring[env.placement.qadr] == 0.0
    with pytest.raises(SpecError, match="downstream.hold_s"):
        downstream_config({"limb": "FR_tip", "success": 0.2, "hold_s": -1})
    with pytest.raises(SpecError, match="downstream.hold_s: expected float"):
        downstream_config({"limb": "FR_tip", "success": 0.2, "hold_s": "half"})
    with pytest.raises(SpecError, match="downstream.reference.correct"):
        downstream_config({"limb": "FR_tip", "success": 0.2, "reference": {"correct": "runs/c"}})
    stepped = tmp_path / "stepped.yaml"                     # restep: on, but the reference is no corrected chain
    stepped.write_text(f"name: stepped\nextends: {ROOT / 'recipes' / 'yuna_door.yaml'}\nrestep: {{enabled: true}}\n")
    with pytest.raises(SpecError, match="restep.enabled"):
        load_downstream(str(stepped), "smoke")


def test_reference_through_the_xmorph_chain(tmp_path):
    """reference.retarget / .correct: a G1 behaviour synthesized on the source robot → retargeter → corrector."""
    from retarget_helpers import clip_set, tiny_config
    from xmorph.correct import CorrectConfig, train_corrector
    from xmorph.downstream.train import reference_source
    from xmorph.retarget.train import train
    from xmorph.spec import load_task

    spec_task = load_task("go2_locomanip")
    train(spec_task, tiny_config("go2_locomanip"), clip_set(spec_task.source), clip_set(spec_task.target),
          tmp_path / "rt", progress=False)
    go2 = load_robot("go2")
    train_corrector(clip_set(go2, count=2), go2, CorrectConfig.from_mapping(
        {"model": {"hidden": 16, "num_blocks": 2}, "train": {"epochs": 1, "batch_size": 1}}), tmp_path / "corr")
    task, _ = load_downstream("go2_push", "smoke")
    task.reference.behaviour, task.reference.seconds = "reach", 2.0
    task.reference.params = {"limb": "right_hand", "count": 1, "x": 0.2, "z": 0.1}
    task.reference.retarget = str(tmp_path / "r?")          # a pattern (xmorph run's stage folders): one match
    clips = reference_clips(task, go2)
    assert len(clips) == 1 and clips[0].robot == "go2" and clips[0].meta["retargeted_from"] == "g1"
    assert abs(clips[0].duration - 2.0) < 0.1 and "corrected" not in clips[0].meta
    task.reference.correct = str(tmp_path / "corr")
    fixed = reference_clips(task, go2)[0]
    assert fixed.meta["corrected"] and fixed.num_frames == clips[0].num_frames
    assert torch.allclose(fixed.root_pos[0, :2], torch.zeros(2, dtype=fixed.root_pos.dtype), atol=1e-6)
    assert reference_source(task) == f"chain:{tmp_path / 'r?'}+{tmp_path / 'corr'} <- synth:reach"
    task.restep = RestepConfig(enabled=True)               # the recipe's restep: section, as the correct stage
    stepped = reference_clips(task, go2)[0]
    assert stepped.meta["restep"]["gait"] == "trot" and not torch.equal(stepped.joint_pos, fixed.joint_pos)
    assert reference_source(task).endswith("+restep <- synth:reach")
    task.restep = RestepConfig()
    task.reference.correct = str(tmp_path / "nothing*")
    with pytest.raises(Exception, match="matches 0 paths"):
        reference_clips(task, go2)
    task.reference.correct = str(tmp_path / "no_such_run")
    with pytest.raises(Exception, match="downstream.reference.correct .*no such run"):
        reference_clips(task, go2)
    task.reference.correct = str(tmp_path / "corr")
    with pytest.raises(Exception, match="task robot is yuna"):
        reference_clips(task, load_robot("yuna"))
