"""Task objects composed into the robot's MJCF with ``dm_control.mjcf``, and their per-world placement.

* ``door``: a mocap frame ``xm_object_frame`` (its pose is per-world *state*, so it is placed at every reset
  without recompiling) carrying a leaf ``xm_object`` on a vertical hinge ``xm_object_joint`` at its left
  edge (+y). Closed (angle 0, a stop) the leaf faces the robot; pushed along +x it opens (angle > 0); with
  ``stiffness`` > 0 a spring closes it again.
  A handle plate on its front face near the free edge holds the site ``xm_object_target``.
* ``box``: a free body ``xm_object`` on the floor (placed through its free joint's qpos); the site
  ``xm_object_target`` is the centre of its rear (−x) face.

Progress is the door angle (rad) or the box's displacement along +x since the reset (m).
A contact sensor ``xm_limb_contact`` reports whether the task limb's body touches the object.
"""

from __future__ import annotations

import numpy as np

from xmorph.downstream.config import SceneCfg

OBJECT, FRAME, JOINT, TARGET, LIMB_SENSOR = "xm_object", "xm_object_frame", "xm_object_joint", "xm_object_target", \
    "xm_limb_contact"
OBJECT_RGBA = (0.78, 0.55, 0.3, 1.0)
HANDLE_RGBA = (0.85, 0.15, 0.1, 1.0)


def add_objects(root, scene: SceneCfg, limb_body: str) -> None:
    """Add ``scene``'s object (at the middle of its placement ranges) and the limb contact sensor to ``root``."""
    x0, y0 = (float(np.mean(scene.pos["x"])), float(np.mean(scene.pos["y"])))
    if scene.object == "door":
        d = scene.door
        frame = root.worldbody.add("body", name=FRAME, mocap=True, pos=[x0, y0, 0.0])
        frame.add("geom", name="xm_door_post", type="box", size=[0.02, 0.02, (d.bottom + d.height) / 2],
                  pos=[0.02, 0.03, (d.bottom + d.height) / 2], rgba=[0.4, 0.4, 0.45, 1], contype=0, conaffinity=0)
        leaf = frame.add("body", name=OBJECT)
        leaf.add("joint", name=JOINT, type="hinge", axis=[0, 0, 1], range=[0.0, 1.6], limited=True,
                 damping=d.damping, frictionloss=d.friction, stiffness=d.stiffness, springref=0.0, armature=0.01)
        leaf.add("geom", name="xm_door_leaf", type="box", size=[d.thickness / 2, d.width / 2, d.height / 2],
                 pos=[d.thickness / 2, -d.width / 2, d.bottom + d.height / 2], mass=d.mass, rgba=list(OBJECT_RGBA))
        hy = -d.width + d.handle_from_edge
        leaf.add("geom", name="xm_door_handle", type="box", size=[0.01, 0.05, 0.03], pos=[-0.01, hy, d.handle_height],
                 mass=0.05, rgba=list(HANDLE_RGBA))
        leaf.add("site", name=TARGET, pos=[-0.02, hy, d.handle_height], size=[0.015], rgba=[1, 1, 0, 1])
        body = leaf
    else:
        b = scene.box
        sx, sy, sz = (float(v) / 2 for v in b.size)
        body = root.worldbody.add("body", name=OBJECT, pos=[x0, y0, sz])
        body.add("freejoint", name=JOINT)
        body.add("geom", name="xm_box", type="box", size=[sx, sy, sz], mass=b.mass, friction=[b.friction, 0.005, 0.0001],
                 rgba=list(OBJECT_RGBA))
        body.add("site", name=TARGET, pos=[-sx, 0.0, 0.0], size=[0.015], rgba=[1, 1, 0, 1])
    root.sensor.add("contact", name=LIMB_SENSOR, body1=root.find("body", limb_body), body2=body, data="found")


class Placement:
    """Per-world object placement and read-out for a compiled model holding :func:`add_objects`' object.

    ``place(ids, qpos, mocap_pos, rng)`` draws (x, y) in the YAML ranges for the reset worlds and writes them
    (mocap frame or free-joint qpos); the drawn positions are kept in :attr:`origin` ([N, 2], m) so that
    progress = door angle, or box x minus its x at the reset."""

    def __init__(self, model, scene: SceneCfg, num_envs: int):
        import mujoco

        self.scene = scene
        j = model.joint(JOINT).id
        self.qadr = int(model.jnt_qposadr[j])
        self.dadr = int(model.jnt_dofadr[j])
        self.target_site = model.site(TARGET).id
        self.mocap = int(model.body_mocapid[model.body(FRAME).id]) if scene.object == "door" else -1
        self.sensor_adr = int(model.sensor_adr[model.sensor(LIMB_SENSOR).id])
        self.is_box = int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_FREE)
        self.height = float(scene.box.size[2]) / 2
        self.origin = np.zeros((num_envs, 2))

    def place(self, ids: np.ndarray, qpos: np.ndarray, mocap_pos: np.ndarray | None, rng: np.random.Generator) -> None:
        n = len(ids)
        xy = np.stack([rng.uniform(*self.scene.pos["x"], n), rng.uniform(*self.scene.pos["y"], n)], -1)
        self.origin[ids] = xy
        if self.is_box:
            qpos[ids, self.qadr:self.qadr + 7] = np.concatenate([xy, np.full((n, 1), self.height),
                                                                  np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))], -1)
        else:
            mocap_pos[ids, self.mocap] = np.concatenate([xy, np.zeros((n, 1))], -1)
            qpos[ids, self.qadr] = 0.0
