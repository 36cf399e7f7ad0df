"""Each robot stands on the floor holding its default pose with its PD gains for 2 s."""

from xmorph.sim.checks import hold_default_pose


def test_holds_default_pose_for_two_seconds(robot):
    result = hold_default_pose(robot, seconds=2.0)
    assert result["final_tilt_deg"] < 10.0, result
    if robot.fixed_base:
        assert result["max_joint_error_rad"] < 0.1, result
    else:
        assert result["max_height_error_m"] <= 0.03, result
