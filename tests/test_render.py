"""Offscreen renders of a robot and of a task (source | target) come out as real pictures."""

import imageio.v3 as iio
import numpy as np

from xmorph.cli import main


def test_spec_show_robot_and_task(tmp_path):
    robot_png, task_png = tmp_path / "go2.png", tmp_path / "task.png"
    assert main(["spec", "show", "go2", "--out", str(robot_png), "--width", "160", "--height", "120"]) == 0
    assert main(["spec", "show", "go2_locomanip", "--out", str(task_png), "--width", "160", "--height", "120"]) == 0
    robot, task = iio.imread(robot_png), iio.imread(task_png)
    assert robot.shape == (120, 160, 3) and task.shape == (120, 320, 3)
    assert robot.std() > 10, "the picture is not blank"
    green = (robot[..., 1] > 150) & (robot[..., 0] < 100) & (robot[..., 2] < 100)
    assert green.sum() > 5, "contact points are drawn as green spheres"
    assert not np.array_equal(task[:, :160], task[:, 160:])
