"""Rendering: offscreen MuJoCo pictures (and later videos) of robots, tasks and motions."""

from xmorph.viz.render import render_robot, render_task, save_png

__all__ = ["render_robot", "render_task", "save_png"]
