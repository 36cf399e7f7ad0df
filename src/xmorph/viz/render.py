"""Offscreen MuJoCo pictures of robots and task specs (``MUJOCO_GL=egl`` works on a headless CPU).

Parts are coloured, contact points drawn as green spheres and end-effectors as yellow/purple spheres,
as in the paper's Figure 7.
"""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import imageio.v3 as iio  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from xmorph.sim.model import build_model, standing_qpos  # noqa: E402

PALETTE = [(0.90, 0.30, 0.25), (0.25, 0.55, 0.90), (0.95, 0.65, 0.15), (0.45, 0.75, 0.35), (0.65, 0.40, 0.85),
           (0.20, 0.75, 0.75), (0.90, 0.45, 0.70), (0.60, 0.50, 0.35)]
GREY = (0.6, 0.6, 0.62)
CONTACT = (0.1, 0.85, 0.2)
EE_COLOURS = [(1.0, 0.85, 0.1), (0.6, 0.2, 0.85)]


def body_parts(spec, model: mujoco.MjModel) -> dict[int, str]:
    """Body id → part name: a body belongs to the part of its own joint, else of its nearest jointed ancestor."""
    joint_part = {j: part for part, joints in spec.parts.items() for j in joints}
    out = {}
    for b in range(1, model.nbody):
        body = b
        while body > 0:
            if model.body_jntnum[body] > 0:
                name = model.joint(model.body_jntadr[body]).name
                if name in joint_part:
                    out[b] = joint_part[name]
                break
            body = model.body_parentid[body]
    return out


def render_robot(spec, part_colours: dict[str, tuple] | None = None, contacts: list[str] | None = None,
                 end_effectors: list[str] | None = None, width: int = 480, height: int = 480) -> np.ndarray:
    """A picture [height, width, 3] uint8 of ``spec`` standing in its default pose.

    Args:
        part_colours: part name → rgb; default one palette colour per part. Unlisted parts are grey.
        contacts: points drawn green (default ``spec.feet``).
        end_effectors: points drawn yellow, purple, … (default the spec's end-effector points).
    """
    if part_colours is None:
        part_colours = {p: PALETTE[i % len(PALETTE)] for i, p in enumerate(spec.parts)}
    contacts = spec.feet if contacts is None else contacts
    end_effectors = list(spec.end_effectors.values()) if end_effectors is None else end_effectors
    robot = build_model(spec, scene=True)
    model = robot.model
    model.vis.global_.offwidth, model.vis.global_.offheight = max(width, 640), max(height, 480)
    parts = body_parts(spec, model)
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if b == 0:
            continue
        model.geom_matid[g] = -1
        model.geom_rgba[g] = (*part_colours.get(parts.get(b, ""), GREY), 1.0)
    data = mujoco.MjData(model)
    data.qpos[:] = standing_qpos(spec, robot)
    mujoco.mj_forward(model, data)
    camera = _camera(model, data)
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        option = mujoco.MjvOption()
        option.geomgroup[:] = [1, 1, 1, 0, 0, 0]  # visual geoms only; collision (group 3) hidden
        renderer.update_scene(data, camera=camera, scene_option=option)
        radius = max(0.03, 0.04 * _robot_size(data))
        for names, colours in ((contacts, [CONTACT]), (end_effectors, EE_COLOURS)):
            for i, name in enumerate(names):
                _add_sphere(renderer.scene, _point_pos(model, data, name), radius, colours[i % len(colours)])
        return renderer.render().copy()


def render_task(task, width: int = 480, height: int = 480) -> np.ndarray:
    """Source and target side by side [height, 2·width, 3]; corresponding parts share a colour."""
    source_colours, target_colours = {}, {}
    for i, group in enumerate(task.correspondences):
        colour = PALETTE[i % len(PALETTE)]
        source_colours.update({p: colour for p in group.source_parts})
        target_colours.update({p: colour for p in group.target_parts})
    left = render_robot(task.source, source_colours, task.source_contacts, [e.source for e in task.end_effectors],
                        width, height)
    right = render_robot(task.target, target_colours, task.target_contacts, [e.target for e in task.end_effectors],
                         width, height)
    return np.concatenate([left, right], axis=1)


def save_png(image: np.ndarray, path) -> None:
    """Write ``image`` [H, W, 3] uint8 to ``path`` (via a temporary file and a rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    iio.imwrite(tmp, image)
    os.replace(tmp, path)


def _point_pos(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> np.ndarray:
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    return data.xpos[body].copy() if body >= 0 else data.site(name).xpos.copy()


def _camera(model: mujoco.MjModel, data: mujoco.MjData) -> mujoco.MjvCamera:
    """A free camera framing all robot bodies from the front-left, slightly above."""
    pts = data.xpos[1:]
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (pts.min(0) + pts.max(0)) / 2
    camera.distance = 2.2 * max(_robot_size(data), 0.4)
    camera.azimuth, camera.elevation = 135.0, -20.0
    return camera


def _robot_size(data: mujoco.MjData) -> float:
    """Diagonal (m) of the box around all body origins."""
    pts = data.xpos[1:]
    return float(np.linalg.norm(pts.max(0) - pts.min(0)))


def _add_sphere(scene: mujoco.MjvScene, pos: np.ndarray, radius: float, rgb: tuple) -> None:
    if scene.ngeom >= scene.maxgeom:
        return
    mujoco.mjv_initGeom(scene.geoms[scene.ngeom], int(mujoco.mjtGeom.mjGEOM_SPHERE), np.array([radius, 0, 0]),
                        pos, np.eye(3).flatten(), np.array([*rgb, 1.0], dtype=np.float32))
    scene.ngeom += 1
