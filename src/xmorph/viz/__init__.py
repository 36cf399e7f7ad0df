"""Rendering: offscreen MuJoCo pictures of robots and tasks (:mod:`.render`), videos of motion clips
(:mod:`.video`: side by side or with a ghost), and matplotlib figures of a clip's curves (:mod:`.plot`).

The video and plot functions load on first use (they pull in torch and matplotlib).
"""

from importlib import import_module

from xmorph.viz.render import render_robot, render_task, save_png

_LAZY = {"render_clip": "video", "render_clips": "video", "ClipVideo": "video", "plot_clip": "plot",
         "foot_contacts": "contact"}

__all__ = ["render_robot", "render_task", "save_png", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(f"xmorph.viz.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'xmorph.viz' has no attribute {name!r}")
