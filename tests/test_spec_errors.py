"""Broken specs give a SpecError naming the file, the key and a fix; `xmorph spec check` exits 1 without a traceback."""

import re
from pathlib import Path

import pytest
import yaml

from xmorph.cli import main
from xmorph.errors import SpecError
from xmorph.spec import load_robot, load_task
from xmorph.spec.paths import SHIPPED_SPECS

GO2 = yaml.safe_load((SHIPPED_SPECS / "robots" / "go2.yaml").read_text())
GO2["mjcf"] = str(SHIPPED_SPECS / "robots" / "assets" / "go2" / "go2.xml")
TASK = yaml.safe_load((SHIPPED_SPECS / "tasks" / "go2_locomotion.yaml").read_text())

OFFSET_JOINT_MJCF = """<mujoco><worldbody><body name="base"><freejoint/>
  <inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/>
  <body name="leg"><joint name="j" pos="0 0 0.1" axis="0 1 0" range="-1 1"/>
    <inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/></body>
</body></worldbody><actuator><position name="j" joint="j" kp="1"/></actuator></mujoco>"""


def _edit(doc, path, value):
    """Set (or delete, for value None) a nested key given as 'a.b.c'."""
    doc = yaml.safe_load(yaml.safe_dump(doc))
    node, keys = doc, path.split(".")
    for k in keys[:-1]:
        node = node[k]
    if value is None:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return doc


ROBOT_CASES = {
    "unknown_key": (_edit(GO2, "feets", ["FL_foot"]), "feets", "feet"),
    "missing_mjcf_file": (_edit(GO2, "mjcf", "nowhere/go2.xml"), "mjcf", "not found"),
    "unknown_joint_in_part": (_edit(GO2, "parts.FL_leg", ["FL_hip_joint", "FL_thigh_joint", "FL_knee_joint"]),
                              "parts.FL_leg[2]", "FL_calf_joint"),
    "overlapping_parts": (_edit(GO2, "parts.FR_leg", ["FL_hip_joint", "FR_thigh_joint", "FR_calf_joint"]),
                          "parts.FR_leg[0]", "disjoint"),
    "unknown_foot": (_edit(GO2, "feet", ["FL_foot", "FR_toe"]), "feet[1]", "FR_foot"),
    "default_pose_outside_limits": (_edit(GO2, "default_pose", {".*_hip_joint": 0.0, ".*_thigh_joint": 0.9,
                                                                 ".*_calf_joint": -0.2}), "default_pose.FL_calf_joint",
                                    "range"),
    "pattern_matches_nothing": (_edit(GO2, "control.kp", {".*_knee_joint": 20.0, ".*": 20.0}),
                                "control.kp..*_knee_joint", "matches no joint"),
    "negative_damping": (_edit(GO2, "control.kd", -1.0), "control.kd.FL_hip_joint", "≥ 0"),
    "unknown_root_body": (_edit(GO2, "root_body", "trunk"), "root_body", "base"),
    "missing_nominal_height": (_edit(GO2, "nominal_base_height", None), "nominal_base_height", "missing"),
    "zero_decimation": (_edit(GO2, "sim.decimation", 0), "sim.decimation", "≥ 1"),
    "unknown_integrator": (_edit(GO2, "sim.integrator", "verlet"), "sim.integrator", "implicitfast"),
    "string_height": (_edit(GO2, "nominal_base_height", "tall"), "nominal_base_height", "expected float"),
    "unknown_end_effector_point": (_edit(GO2, "end_effectors.FL_paw", "FL_hand"), "end_effectors.FL_paw", "FL_foot"),
}

TASK_CASES = {
    "unknown_family": (_edit(TASK, "family", "dancing"), "family", "loco_manip"),
    "unknown_target_part": (_edit(TASK, "correspondences.legs.target", ["FL_leg", "FR_leg", "RL_leg", "RR_arm"]),
                            "correspondences.legs.target[3]", "RR_leg"),
    "unknown_source_robot": (_edit(TASK, "source", "h1"), "source", "g1"),
    "loco_manip_without_end_effectors": (_edit(TASK, "family", "loco_manip"), "end_effectors", "at least one"),
    "unknown_contact": (_edit(TASK, "contacts.target", ["FL_foot", "FR_foot", "RL_foot", "RR_paw"]),
                        "contacts.target[3]", "RR_foot"),
    "part_in_two_groups": (_edit(TASK, "correspondences.arms", {"source": ["left_arm"], "target": ["FL_leg"]}),
                           "correspondences.arms.target[0]", "already"),
}


def _write(tmp_path, name, doc):
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _assert_error(exc: SpecError, path: Path, key: str, hint: str):
    message = str(exc)
    assert str(path) in message, message
    assert exc.key == key, message
    assert hint in message, message


@pytest.mark.parametrize("case", sorted(ROBOT_CASES))
def test_broken_robot_spec(tmp_path, case):
    doc, key, hint = ROBOT_CASES[case]
    path = _write(tmp_path, case, doc)
    with pytest.raises(SpecError) as info:
        load_robot(path)
    _assert_error(info.value, path, key, hint)


@pytest.mark.parametrize("case", sorted(TASK_CASES))
def test_broken_task_spec(tmp_path, case):
    doc, key, hint = TASK_CASES[case]
    path = _write(tmp_path, case, doc)
    with pytest.raises(SpecError) as info:
        load_task(path)
    _assert_error(info.value, path, key, hint)


def test_malformed_yaml_names_the_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: go2\nparts:\n  FL_leg: [a, b\n  FR_leg: [c]\n")
    with pytest.raises(SpecError) as info:
        load_robot(path)
    assert "malformed YAML" in str(info.value) and re.search(r"line \d+", str(info.value))


def test_joint_with_offset_is_rejected(tmp_path):
    (tmp_path / "bot.xml").write_text(OFFSET_JOINT_MJCF)
    path = _write(tmp_path, "bot", {"name": "bot", "mjcf": "bot.xml", "root_body": "base",
                                    "nominal_base_height": 0.3, "control": {"kp": 1.0, "kd": 0.1}})
    with pytest.raises(SpecError) as info:
        load_robot(path)
    assert "pos=" in str(info.value) and "body's pos" in str(info.value)


def test_mjcf_that_does_not_parse(tmp_path):
    (tmp_path / "bot.xml").write_text("<mujoco><worldbody><body name='a'></worldbody></mujoco>")
    path = _write(tmp_path, "bot", {"name": "bot", "mjcf": "bot.xml", "root_body": "a", "nominal_base_height": 0.3})
    with pytest.raises(SpecError) as info:
        load_robot(path)
    assert str(path) in str(info.value) and "bot.xml" in str(info.value)


def test_missing_mount_body(tmp_path):
    doc = {"name": "bad_mount", "compose": {"base": "b2", "mounts": [{"robot": "z1", "body": "back_plate"}]}}
    path = _write(tmp_path, "bad_mount", doc)
    with pytest.raises(SpecError) as info:
        load_robot(path)
    assert "back_plate" in str(info.value) and "base_link" in str(info.value)


def test_mounting_a_floating_robot_is_rejected(tmp_path):
    doc = {"name": "two_dogs", "compose": {"base": "b2", "mounts": [{"robot": "go2", "body": "base_link"}]}}
    path = _write(tmp_path, "two_dogs", doc)
    with pytest.raises(SpecError) as info:
        load_robot(path)
    assert info.value.key == "compose.mounts[0].robot"


def test_spec_check_cli_reports_and_exits_1(tmp_path, capsys):
    good = SHIPPED_SPECS / "robots" / "go2.yaml"
    bad = _write(tmp_path, "unknown_foot", ROBOT_CASES["unknown_foot"][0])
    assert main(["spec", "check", str(good), str(bad)]) == 1
    out = capsys.readouterr().out
    assert "FR_toe" in out and "1 of 2 spec files valid" in out and "Traceback" not in out


def test_spec_info_of_unknown_robot_exits_1(capsys):
    assert main(["spec", "info", "go3"]) == 1
    assert "go2" in capsys.readouterr().err
