"""The shipped robot and task specs: they load, match the real robots' joint counts, compose, and round-trip."""

import json

import numpy as np
import pytest
import yaml

from conftest import TASKS
from xmorph.cli import main
from xmorph.spec import load_robot, load_task
from xmorph.spec.bootstrap import bootstrap_robot_yaml
from xmorph.spec.paths import SHIPPED_SPECS

JOINTS = {"g1": 29, "go2": 12, "yuna": 18, "b2": 12, "z1": 7, "b2_z1": 19}


def test_shipped_robot(robot):
    assert robot.num_joints == JOINTS[robot.name]
    lo, hi = robot.joint_limits.T
    assert (lo < hi).all() and ((robot.default_pose >= lo) & (robot.default_pose <= hi)).all()
    covered = [j for js in robot.parts.values() for j in js]
    assert sorted(covered) == sorted(robot.joint_names), "every shipped robot's parts cover all its joints"
    assert robot.warnings == []
    assert (robot.kp > 0).all() and (robot.effort_limit > 0).all()


def test_joint_order_is_the_real_robots():
    assert load_robot("go2").joint_names[:3] == ["FL_hip_joint", "FL_thigh_joint", "FL_calf_joint"]
    assert load_robot("go2").joint_names[3] == "FR_hip_joint"
    g1 = load_robot("g1").joint_names
    assert g1[0] == "left_hip_pitch_joint" and g1[12] == "waist_yaw_joint" and g1[-1] == "right_wrist_yaw_joint"
    assert load_robot("yuna").joint_names[:4] == ["1FL_base", "1FL_shoulder", "1FL_elbow", "2FR_base"]


def test_b2_z1_is_composed_from_b2_and_z1():
    b2, z1, b2z1 = load_robot("b2"), load_robot("z1"), load_robot("b2_z1")
    assert b2z1.joint_names == b2.joint_names + [f"z1/{j}" for j in z1.joint_names]
    assert b2z1.total_mass == pytest.approx(b2.total_mass + z1.total_mass, abs=1e-9)
    assert b2z1.parts["arm"] == [f"z1/joint{i}" for i in range(1, 7)]
    assert b2z1.end_effectors["gripper"] == "z1/gripperStator"
    np.testing.assert_allclose(b2z1.kp, np.concatenate([b2.kp, z1.kp]))
    model = b2z1.robot_model
    mount = model.site("arm_mount")
    assert model.body(int(mount.bodyid[0])).name == "base_link"
    np.testing.assert_allclose(mount.pos, [0.142, 0.0, 0.14])


def test_an_arm_mounts_on_any_robot(tmp_path):
    path = tmp_path / "go2_arm.yaml"
    path.write_text(yaml.safe_dump({"name": "go2_arm", "compose": {"base": "go2", "mounts": [
        {"robot": "z1", "body": "base", "pos": [0.0, 0.0, 0.06], "prefix": "arm"}]},
        "end_effectors": {"hand": "arm/gripperStator"}}))
    spec = load_robot(path)
    assert spec.num_joints == 19 and spec.joint_names[12] == "arm/joint1"
    assert spec.end_effectors["hand"] == "arm/gripperStator" and spec.end_effectors["FL_paw"] == "FL_foot"


@pytest.mark.parametrize("name", TASKS)
def test_shipped_task(name):
    task = load_task(name)
    assert task.source.name == "g1"
    assert (task.family == "loco_manip") == bool(task.end_effectors)
    for group in task.correspondences:
        assert task.joints_of("source", group) and task.joints_of("target", group)


def test_same_robot_serves_both_families():
    loco, manip = load_task("go2_locomotion"), load_task("go2_locomanip")
    assert loco.target is manip.target
    assert [c.name for c in manip.correspondences] == ["legs", "left_arm", "right_arm"]
    assert manip.joints_of("target", manip.correspondences[0]) == [
        "RL_hip_joint", "RL_thigh_joint", "RL_calf_joint", "RR_hip_joint", "RR_thigh_joint", "RR_calf_joint"]


@pytest.mark.parametrize("robot_name", ["go2", "g1", "yuna"])
def test_spec_init_bootstraps_a_valid_spec(tmp_path, robot_name):
    mjcf = SHIPPED_SPECS / "robots" / "assets" / robot_name / f"{robot_name}.xml"
    out = tmp_path / f"my_{robot_name}.yaml"
    assert main(["spec", "init", "--mjcf", str(mjcf), "--name", f"my_{robot_name}", "--out", str(out)]) == 0
    spec, shipped = load_robot(out), load_robot(robot_name)
    assert spec.joint_names == shipped.joint_names
    assert sorted(map(sorted, spec.parts.values())) == sorted(map(sorted, shipped.parts.values()))
    assert spec.nominal_base_height == pytest.approx(shipped.nominal_base_height, abs=2e-3)
    np.testing.assert_allclose(spec.default_pose, shipped.default_pose, atol=1e-4)
    assert len(spec.feet) >= 2 and main(["spec", "check", str(out)]) == 0


def test_spec_init_names_legs_and_arms(tmp_path):
    text = bootstrap_robot_yaml(SHIPPED_SPECS / "robots" / "assets" / "g1" / "g1.xml", "x", tmp_path / "x.yaml")
    assert list(yaml.safe_load(text)["parts"]) == ["left_leg", "right_leg", "waist", "left_arm", "right_arm"]


def test_spec_init_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "go2.yaml"
    out.write_text("keep me")
    mjcf = SHIPPED_SPECS / "robots" / "assets" / "go2" / "go2.xml"
    assert main(["spec", "init", "--mjcf", str(mjcf), "--name", "go2", "--out", str(out)]) == 1
    assert out.read_text() == "keep me" and "--force" in capsys.readouterr().err


def test_spec_info_json(capsys):
    assert main(["spec", "info", "go2", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["num_joints"] == 12 and info["total_mass_kg"] == pytest.approx(15.206, abs=1e-3)
    assert info["feet"] == ["FL_foot", "FR_foot", "RL_foot", "RR_foot"]
    assert info["joints"][2]["name"] == "FL_calf_joint" and info["joints"][2]["upper"] < 0


def test_spec_check_all_shipped_specs(capsys):
    assert main(["spec", "check", str(SHIPPED_SPECS)]) == 0
    assert "12 of 12 spec files valid" in capsys.readouterr().out
