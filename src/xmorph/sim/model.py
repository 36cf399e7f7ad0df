"""Compiled MuJoCo models of a robot spec: floor scene, spec gains written into the actuators.

The robot YAML is the single source of truth for PD gains, effort limits and the physics step:
:func:`build_model` writes them into the compiled model, whatever the XML says.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from xmorph.sim import mjcf as mjcf_io


@dataclass
class RobotModel:
    """An ``MjModel`` with the index maps from the spec's names.

    Attributes:
        model: the compiled model (with a floor when built with ``scene=True``).
        qpos_index: [n] qpos address of each spec joint (MJCF order).
        dof_index: [n] qvel address of each spec joint.
        actuator_index: [n] actuator driving each spec joint.
        root_qpos: slice of the free joint's 7 qpos (xyz + quat w,x,y,z), or None for a fixed base.
    """

    model: mujoco.MjModel
    qpos_index: np.ndarray
    dof_index: np.ndarray
    actuator_index: np.ndarray
    root_qpos: slice | None


def build_model(spec, scene: bool = True) -> RobotModel:
    """Compile ``spec`` (a RobotSpec) into a RobotModel; ``scene`` adds a floor plane and a light."""
    root = spec.mjcf()
    if scene:
        _add_floor(root)
    model = mjcf_io.compile_mjcf(root, spec.file, "mjcf")
    model.opt.timestep = spec.sim_dt
    model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{spec.integrator.upper()}")
    joint_ids = [model.joint(j).id for j in spec.joint_names]
    actuators = np.empty(len(joint_ids), dtype=np.int64)
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) and model.actuator_trnid[a, 0] in joint_ids:
            actuators[joint_ids.index(model.actuator_trnid[a, 0])] = a
    for i, a in enumerate(actuators):  # a position servo: force = kp (ctrl - q) - kd qdot, clipped to the effort
        model.actuator_gaintype[a] = mujoco.mjtGain.mjGAIN_FIXED
        model.actuator_biastype[a] = mujoco.mjtBias.mjBIAS_AFFINE
        model.actuator_gainprm[a, :] = 0.0
        model.actuator_biasprm[a, :] = 0.0
        model.actuator_gainprm[a, 0] = spec.kp[i]
        model.actuator_biasprm[a, 1] = -spec.kp[i]
        model.actuator_biasprm[a, 2] = -spec.kd[i]
        model.actuator_forcelimited[a] = 1
        model.actuator_forcerange[a] = (-spec.effort_limit[i], spec.effort_limit[i])
        model.actuator_ctrllimited[a] = 1
        model.actuator_ctrlrange[a] = spec.joint_limits[i]
    root_qpos = None
    if not spec.fixed_base:
        free = model.body_jntadr[model.body(spec.root_body).id]
        adr = model.jnt_qposadr[free]
        root_qpos = slice(adr, adr + 7)
    return RobotModel(model=model, qpos_index=np.array([model.jnt_qposadr[j] for j in joint_ids]),
                      dof_index=np.array([model.jnt_dofadr[j] for j in joint_ids]), actuator_index=actuators,
                      root_qpos=root_qpos)


def standing_qpos(spec, robot: RobotModel) -> np.ndarray:
    """The standing state: root at ``(0, 0, nominal_base_height)`` upright, joints at the default pose."""
    qpos = robot.model.qpos0.copy()
    if robot.root_qpos is not None:
        qpos[robot.root_qpos] = [0.0, 0.0, spec.nominal_base_height, 1.0, 0.0, 0.0, 0.0]
    qpos[robot.qpos_index] = spec.default_pose
    return qpos


def _add_floor(root) -> None:
    """A checker floor at z = 0 that collides with every robot geom, a sky and a light."""
    root.asset.add("texture", name="xm_grid", type="2d", builtin="checker", rgb1=[0.25, 0.27, 0.3],
                   rgb2=[0.35, 0.37, 0.4], width=256, height=256, mark="edge", markrgb=[0.5, 0.5, 0.5])
    root.asset.add("material", name="xm_floor", texture="xm_grid", texrepeat=[8, 8], reflectance=0.05)
    root.asset.add("texture", name="xm_sky", type="skybox", builtin="gradient", rgb1=[0.6, 0.75, 0.9],
                   rgb2=[0.95, 0.95, 1.0], width=128, height=128)
    root.worldbody.add("geom", name="floor", type="plane", size=[0, 0, 0.05], material="xm_floor",
                       contype=1, conaffinity=1, condim=3, friction=[1.0, 0.005, 0.0001])
    root.worldbody.add("light", name="xm_sun", pos=[0, 0, 4], dir=[0, 0, -1], directional=True,
                       diffuse=[0.7, 0.7, 0.7], castshadow=False)
