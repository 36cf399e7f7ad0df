"""Dynamic feasibility of a reference (beyond the paper, whose corrector does not check it).

For every frame, MuJoCo inverse dynamics (``mj_inverse``, contacts disabled) gives the generalised force
τ = M(q) q̈ + c(q, q̇) that the motion needs: 6 components on the floating base and n on the joints. The base
components can only come from ground reaction forces at the feet in contact, so we solve, per frame,

    min ‖J_baseᵀ f − τ_base‖²   over f = Σ β_i d_i, β ≥ 0     (non-negative least squares)

with d_i the 4 edges of a linearised friction pyramid (coefficient ``friction``) at each foot in contact
(foot contact-surface height ≤ ``contact_height``). Then:

- the joint torques the motion needs are τ_joint − J_jointᵀ f, compared with the spec's effort limits;
- the base wrench left unexplained, ‖J_baseᵀ f − τ_base‖ (force part, in units of the robot's weight), says
  whether the ground could have produced the motion at all (e.g. a base that floats, or pushes sideways
  harder than friction allows).

What this can conclude: a reference that needs more torque than the motors have, or base forces that no
contact set consistent with its own feet can supply, is not trackable as it is. What it cannot: the force
split among several feet in contact is not unique (we take the NNLS one, not the one a controller would
use), the pyramid is an inner approximation of the cone, velocities and accelerations come from finite
differences of a kinematic reference (noise inflates them), and MuJoCo's soft contacts (``mj_inverse`` with
contacts on) would assign forces from penetration depth, which a kinematic reference does not model — so
we leave them off. Passing is necessary, not sufficient, for a tracker to succeed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from xmorph.motion.clip import MotionClip


@dataclass(frozen=True)
class FeasibilityParams:
    friction: float = 0.8              # Coulomb coefficient of the friction pyramid
    contact_height: float = 0.03       # m: a foot whose contact surface is this low is in contact
    torque_margin: float = 1.0         # flag joints needing more than this × effort limit
    max_overlimit_fraction: float = 0.05   # trackable: at most this fraction of frames over a torque limit
    max_unexplained_weight: float = 0.25   # a frame is contact-infeasible above this unexplained force / weight
    max_infeasible_fraction: float = 0.10  # trackable: at most this fraction of contact-infeasible frames


def _qpos_qvel_qacc(clip: MotionClip, robot, model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    T, dt = clip.num_frames, clip.dt
    qpos = np.tile(model.qpos0, (T, 1))
    qpos[:, robot.qpos_index] = clip.joint_pos.double().numpy()
    if robot.root_qpos is not None:
        qpos[:, robot.root_qpos] = np.concatenate([clip.root_pos.double().numpy(), clip.root_quat.double().numpy()], 1)
    diff = np.zeros((T - 1, model.nv))
    for t in range(T - 1):
        mujoco.mj_differentiatePos(model, diff[t], dt, qpos[t], qpos[t + 1])
    qvel = np.zeros((T, model.nv))                # central differences of the positions inside, one-sided at ends
    qvel[0], qvel[-1] = diff[0], diff[-1]
    qvel[1:-1] = 0.5 * (diff[1:] + diff[:-1])
    qacc = np.gradient(qvel, dt, axis=0)
    return qpos, qvel, qacc


def _pyramid(mu: float) -> np.ndarray:
    """[3, 4] unit edges of the friction pyramid for a z-up contact normal."""
    edges = np.array([[mu, 0, 1], [-mu, 0, 1], [0, mu, 1], [0, -mu, 1]], dtype=np.float64)
    return (edges / np.linalg.norm(edges, axis=1, keepdims=True)).T


def feasibility_report(clip: MotionClip, spec, params: FeasibilityParams | None = None) -> dict:
    """Per-clip report: required torques vs effort limits, contact-force feasibility, and ``trackable``."""
    from scipy.optimize import nnls

    from xmorph.metrics.common import foot_contact_offsets
    from xmorph.sim.model import build_model

    params = params or FeasibilityParams()
    clip.check_robot(spec)
    robot = build_model(spec, scene=False)
    model = robot.model
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    data = mujoco.MjData(model)
    qpos, qvel, qacc = _qpos_qvel_qacc(clip, robot, model)
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f) for f in spec.feet]
    bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f) for f in spec.feet]
    offsets = foot_contact_offsets(spec)
    base = np.arange(6) if robot.root_qpos is not None else np.zeros(0, dtype=int)
    joints = robot.dof_index
    weight = float(model.body_mass.sum()) * float(np.linalg.norm(model.opt.gravity))
    edges = _pyramid(params.friction)
    T = clip.num_frames
    torque = np.zeros((T, spec.num_joints))
    unexplained = np.zeros(T)
    grf = np.zeros((T, 3))
    contacts = np.zeros(T, dtype=int)
    jac = np.zeros((3, model.nv))
    for t in range(T):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[t], qvel[t], qacc[t]
        mujoco.mj_inverse(model, data)
        tau = data.qfrc_inverse.copy()
        columns = []
        for k, (s, b) in enumerate(zip(sites, bodies)):
            point = data.site_xpos[s] if s >= 0 else data.xpos[b]
            if point[2] - offsets[k] > params.contact_height:
                continue
            contact_point = point - np.array([0.0, 0.0, offsets[k]])
            mujoco.mj_jac(model, data, jac, None, contact_point, int(model.site_bodyid[s]) if s >= 0 else b)
            columns.append(jac.T @ edges)                     # [nv, 4]: generalised force of each edge
        contacts[t] = len(columns)
        f_gen = np.zeros(model.nv)
        if columns and len(base):
            basis = np.concatenate(columns, 1)                # [nv, 4K']
            beta, _ = nnls(basis[base], tau[base])
            f_gen = basis @ beta
            grf[t] = (np.concatenate([edges] * len(columns), 1) @ beta)
        resid = tau[base] - f_gen[base]
        unexplained[t] = np.linalg.norm(resid[:3]) / weight if len(base) else 0.0
        torque[t] = tau[joints] - f_gen[joints]
    ratio = np.abs(torque) / np.maximum(spec.effort_limit, 1e-9)
    over = (ratio > params.torque_margin).any(axis=1)
    infeasible = unexplained > params.max_unexplained_weight
    worst = int(ratio.max(axis=0).argmax())
    report = {
        "clip": clip.name, "frames": T,
        "torque_ratio_max": float(ratio.max()), "torque_ratio_p95": float(np.percentile(ratio.max(axis=1), 95)),
        "worst_joint": spec.joint_names[worst], "worst_joint_torque_nm": float(np.abs(torque[:, worst]).max()),
        "worst_joint_limit_nm": float(spec.effort_limit[worst]),
        "overlimit_fraction": float(over.mean()),
        "unexplained_force_p95_weight": float(np.percentile(unexplained, 95)),
        "contact_infeasible_fraction": float(infeasible.mean()),
        "no_contact_fraction": float((contacts == 0).mean()),
        "grf_z_mean_weight": float(grf[:, 2].mean() / weight),
        "params": asdict(params),
    }
    reasons = []
    if report["overlimit_fraction"] > params.max_overlimit_fraction:
        reasons.append(f"needs more than {params.torque_margin:g}× the effort limit on {100 * over.mean():.1f}% "
                       f"of frames (worst {report['worst_joint']}: {report['worst_joint_torque_nm']:.1f} N·m "
                       f"vs {report['worst_joint_limit_nm']:.1f})")
    if report["contact_infeasible_fraction"] > params.max_infeasible_fraction:
        reasons.append(f"{100 * infeasible.mean():.1f}% of frames need a base force the feet in contact cannot "
                       f"supply (> {params.max_unexplained_weight:g} × weight unexplained)")
    report["trackable"] = not reasons
    report["reasons"] = reasons
    return report
