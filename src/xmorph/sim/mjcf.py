"""MJCF loading and composition with ``dm_control.mjcf``.

A composite robot (e.g. B2 carrying a Z1 arm) is built by attaching child MJCF models to named
bodies of a base model at a given pose; names of the child become ``<prefix>/<name>``.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco

os.environ.setdefault("MUJOCO_GL", "egl")  # dm_control reads it at import; egl works headless on CPU.

from dm_control import mjcf  # noqa: E402

from xmorph.errors import SpecError  # noqa: E402


def load_mjcf(path: str | Path, spec_file: str | Path, key: str) -> "mjcf.RootElement":
    """Parse an MJCF file into a mutable ``mjcf.RootElement``; errors name ``spec_file`` and ``key``."""
    path = Path(path)
    if not path.is_file():
        raise SpecError(str(spec_file), key, f"MJCF file not found: {path}", "give a path relative to the YAML file")
    try:
        return mjcf.from_path(str(path))
    except Exception as exc:  # dm_control raises many types for bad XML
        raise SpecError(str(spec_file), key, f"MJCF {path} does not parse: {exc}", "fix the XML") from None


def attach(parent: "mjcf.RootElement", child: "mjcf.RootElement", mount_body: str, pos, quat, prefix: str,
           mount_name: str, spec_file: str | Path, key: str) -> None:
    """Attach the fixed-base ``child`` to body ``mount_body`` of ``parent`` at ``pos``/``quat`` (w,x,y,z).

    The mount is a site named ``mount_name`` on ``mount_body``; the child's options are the parent's.
    """
    body = parent.find("body", mount_body)
    if body is None:
        bodies = [b.name for b in parent.find_all("body") if b.name]
        from xmorph.errors import closest

        raise SpecError(str(spec_file), key, f"mount body {mount_body!r} not in the base MJCF", closest(mount_body, bodies))
    for key_el in list(child.keyframe.all_children()):
        key_el.remove()  # keyframes of the parts do not fit the composite's qpos; xmorph makes its own
    child.model = prefix
    site = body.add("site", name=mount_name, pos=list(pos), quat=list(quat), size=[0.01], group=5)
    site.attach(child)


def compile_mjcf(root: "mjcf.RootElement", spec_file: str | Path, key: str) -> mujoco.MjModel:
    """Compile an ``mjcf.RootElement`` into an ``MjModel``; MuJoCo's compile errors become :class:`SpecError`."""
    try:
        return mujoco.MjModel.from_xml_string(root.to_xml_string(), assets=root.get_assets())
    except Exception as exc:
        raise SpecError(str(spec_file), key, f"MJCF does not compile: {exc}", "fix the XML") from None
