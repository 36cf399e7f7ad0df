"""Observation, reward and termination terms: plain functions registered by name.

Every term takes the environment first and its parameters as keywords (named in the recipe's ``track:``
section) and returns a tensor over the N worlds: observations ``[N, d]``, rewards ``[N]`` (unweighted; the
env multiplies by the recipe weight and by the control dt), terminations ``[N]`` bool.

The env exposes its current state as ``env.s`` (see :class:`xmorph.track.env.State`) and the reference as
``env.ref(key, offset)`` (the reference frame ``t + offset`` of each world's clip, clamped to the clip).
Frames: ``*_b`` = base frame, ``*_h`` = heading frame (yaw only) centred on the root, ``*_w`` = world.
Tracking rewards are DeepMimic/mjlab kernels exp(−err/σ²).
"""

from __future__ import annotations

import inspect
from typing import Callable

import torch

from xmorph.motion.contact_terms import clearance_shortfall

OBSERVATIONS: dict[str, Callable] = {}
REWARDS: dict[str, Callable] = {}
TERMINATIONS: dict[str, Callable] = {}


def _register(table: dict[str, Callable]):
    def deco(fn=None, *, name: str | None = None):
        if fn is None:
            return lambda f: deco(f, name=name)
        table[name or fn.__name__] = fn
        return fn
    return deco


observation, reward, termination = _register(OBSERVATIONS), _register(REWARDS), _register(TERMINATIONS)


def term_params(fn: Callable) -> dict[str, object]:
    """Keyword parameters of a term with their defaults (``inspect.Parameter.empty`` when required)."""
    return {n: p.default for n, p in list(inspect.signature(fn).parameters.items())[1:]}


def _offsets(offsets) -> list[int]:
    return [int(k) for k in (offsets if isinstance(offsets, (list, tuple)) else [offsets])]


# ----------------------------------------------------------------------------------------- observations
@observation
def base_ang_vel(env) -> torch.Tensor:
    """Base angular velocity in the base frame (rad/s) — an IMU gyro."""
    return env.s.ang_vel_b


@observation
def projected_gravity(env) -> torch.Tensor:
    """Unit gravity in the base frame — an IMU's tilt."""
    return env.s.gravity_b


@observation
def joint_pos(env) -> torch.Tensor:
    """Joint positions relative to the default pose (rad)."""
    return env.s.q - env.default_pose


@observation
def joint_vel(env) -> torch.Tensor:
    return env.s.qd


@observation
def last_action(env) -> torch.Tensor:
    return env.s.action


@observation
def ref_joint_pos(env, offsets=(0, 1)) -> torch.Tensor:
    """Reference joint positions (relative to the default pose) at frame offsets H."""
    return torch.cat([env.ref("joint_pos", k) - env.default_pose for k in _offsets(offsets)], dim=-1)


@observation
def ref_base_lin_vel(env, offsets=(0, 1)) -> torch.Tensor:
    """Reference base linear velocity in the reference's base frame (m/s) at offsets H."""
    return torch.cat([env.ref("lin_vel_b", k) for k in _offsets(offsets)], dim=-1)


@observation
def ref_base_ang_vel(env, offsets=(0, 1)) -> torch.Tensor:
    return torch.cat([env.ref("ang_vel_b", k) for k in _offsets(offsets)], dim=-1)


@observation
def ref_base_orientation(env, offsets=(0, 1)) -> torch.Tensor:
    """Reference base orientation relative to the robot's: 6-D code of R_robotᵀ R_ref at offsets H."""
    rt = env.s.root_rot.transpose(1, 2)
    return torch.cat([(rt @ env.ref("root_rot2", k)).transpose(1, 2).flatten(1) for k in _offsets(offsets)], dim=-1)


@observation
def ref_projected_gravity(env, offsets=(0, 1)) -> torch.Tensor:
    return torch.cat([env.ref("gravity_b", k) for k in _offsets(offsets)], dim=-1)


@observation
def ref_points(env, offsets=(0, 1)) -> torch.Tensor:
    """Reference feet / end-effector positions in the reference's heading frame (m) at offsets H."""
    return torch.cat([env.ref("points_h", k).flatten(1) for k in _offsets(offsets)], dim=-1)


@observation
def body_pos(env) -> torch.Tensor:
    """(privileged) All body positions relative to the root, in the base frame (m)."""
    rel = env.s.body_pos_w - env.s.root_pos.unsqueeze(1)
    return (rel @ env.s.root_rot).flatten(1)


@observation
def points_error(env) -> torch.Tensor:
    """(privileged) Feet/end-effector positions minus the reference's, heading frame (m)."""
    return (env.s.points_h - env.ref("points_h")).flatten(1)


@observation(name="base_height_error")
def obs_base_height_error(env) -> torch.Tensor:
    """(privileged) Root height minus the reference's (m)."""
    return (env.s.root_pos[:, 2] - env.ref("root_pos")[:, 2]).unsqueeze(-1)


@observation
def root_pos_error(env) -> torch.Tensor:
    """(privileged) Reference root position relative to the robot's, base frame (m)."""
    return ((env.ref("root_pos") - env.s.root_pos).unsqueeze(1) @ env.s.root_rot).squeeze(1)


@observation
def root_lin_vel(env) -> torch.Tensor:
    """(privileged) True base linear velocity, base frame (m/s)."""
    return env.s.lin_vel_b


@observation
def joint_torque(env, scale: float = 0.05) -> torch.Tensor:
    """(privileged) Actuator torques (N·m) × ``scale``."""
    return env.s.torque * scale


@observation
def foot_contact(env) -> torch.Tensor:
    """(privileged) Foot contact states (0/1)."""
    return env.s.feet_contact.float()


@observation
def motion_id(env) -> torch.Tensor:
    """(privileged) Motion identity of each world's clip, [N, 9]: the clip's fixed-size kinematic descriptor
    (``ReferenceLibrary.DESCRIPTOR``: mean/std base velocity and yaw rate, mean height error, stance fraction) and
    the phase in the clip (0…1). Unlike a one-hot over the training clips it is defined for unseen clips and its
    size does not depend on how many clips there are."""
    return torch.cat([env.library.descriptor[env.clip], env.phase().unsqueeze(-1)], dim=-1)


# ----------------------------------------------------------------------------------------- rewards
def _sole_heights(env) -> torch.Tensor:
    """[N, K] each foot's contact surface above the floor (m): its point's height minus the foot radius."""
    return env.s.points_w[:, :env.num_feet, 2] - env.foot_offsets


def _foot_speeds(env) -> torch.Tensor:
    """[N, K] each foot point's horizontal world speed (m/s)."""
    return env.s.points_vel_w[:, :env.num_feet, :2].norm(dim=-1)


def _near_floor(env, sigma: float) -> torch.Tensor:
    """[N, K] exp(−(h/σ)²) of each foot's sole height h (m, clamped at 0): 1 on the floor, → 0 above σ."""
    return torch.exp(-(_sole_heights(env).clamp(min=0.0) / sigma).square())


def _kernel(err: torch.Tensor, sigma: float) -> torch.Tensor:
    return torch.exp(-err / (sigma * sigma))


@reward
def joint_pos_imitation(env, sigma: float = 0.5, joints=None) -> torch.Tensor:
    """exp(−mean_j (q − q_ref)² / σ²) over ``joints`` (names, part names or regexes; default all)."""
    j = env.joint_ids(joints)
    return _kernel((env.s.q[:, j] - env.ref("joint_pos")[:, j]).square().mean(-1), sigma)


@reward
def projected_gravity_imitation(env, sigma: float = 0.3) -> torch.Tensor:
    return _kernel((env.s.gravity_b - env.ref("gravity_b")).square().sum(-1), sigma)


@reward
def foot_pos_imitation(env, sigma: float = 0.1) -> torch.Tensor:
    """Feet positions in the heading frame relative to the root, mean over feet of squared error."""
    k = env.num_feet
    return _kernel((env.s.points_h[:, :k] - env.ref("points_h")[:, :k]).square().sum(-1).mean(-1), sigma)


@reward
def ee_pos_imitation(env, sigma: float = 0.1) -> torch.Tensor:
    """End-effector positions in the heading frame (the spec's end_effectors)."""
    e = env.ee_ids
    return _kernel((env.s.points_h[:, e] - env.ref("points_h")[:, e]).square().sum(-1).mean(-1), sigma)


@reward
def world_foot_pos_imitation(env, sigma: float = 0.3) -> torch.Tensor:
    k = env.num_feet
    return _kernel((env.s.points_w[:, :k] - env.ref("points_w")[:, :k]).square().sum(-1).mean(-1), sigma)


@reward
def foot_height_imitation(env, sigma: float = 0.14) -> torch.Tensor:
    """exp(−Σ_feet (z_foot − z_ref)² / σ²), world foot heights (m): the authors' DecAP tracker's
    ``imitate_foot_height`` (exp(−50 Σ dz²) on Go2 ≈ σ 0.14). Table 13 has no such term and no recipe uses it:
    at weight 1, with σ 0.14 or 0.05, it did not stop the Go2 teachers keeping their feet on the floor
    (docs/tracking.md, "Reading foot slip")."""
    k = env.num_feet
    return _kernel((env.s.points_w[:, :k, 2] - env.ref("points_w")[:, :k, 2]).square().sum(-1), sigma)


@reward
def swing_clearance(env, height: float = 0.05, speed: float = 0.3, sigma: float = 0.03) -> torch.Tensor:
    """exp(−Σ_feet max(height − h, 0)² · tanh(‖v_xy‖ / speed) / σ²): h = the foot's sole above the floor (m),
    v_xy its horizontal world speed (m/s). A foot that moves over the floor lower than ``height`` costs; a still
    foot or one that clears ``height`` does not, so feet may stand or step but not shuffle (Isaac Lab's Spot
    ``foot_clearance``, made one-sided). Table 13 has no such term and no recipe uses it: at weight 1 the Go2
    teachers slid their feet less instead of stepping, and on planted references the corrected-trained one
    still slipped twice as much as the raw-trained one (docs/tracking.md, "Reading foot slip")."""
    cost = clearance_shortfall(_sole_heights(env), _foot_speeds(env), height, speed)
    return _kernel(cost.sum(-1), sigma)


@reward
def world_base_pos_imitation(env, sigma: float = 0.3) -> torch.Tensor:
    return _kernel((env.s.root_pos - env.ref("root_pos")).square().sum(-1), sigma)


@reward
def lin_vel_xy(env, sigma: float = 0.5) -> torch.Tensor:
    """Base-frame xy velocity vs the reference's."""
    return _kernel((env.s.lin_vel_b[:, :2] - env.ref("lin_vel_b")[:, :2]).square().sum(-1), sigma)


@reward
def lin_vel_z(env, sigma: float = 0.5) -> torch.Tensor:
    return _kernel((env.s.lin_vel_b[:, 2] - env.ref("lin_vel_b")[:, 2]).square(), sigma)


@reward
def yaw_rate(env, sigma: float = 0.5) -> torch.Tensor:
    return _kernel((env.s.ang_vel_b[:, 2] - env.ref("ang_vel_b")[:, 2]).square(), sigma)


@reward
def base_height_error(env) -> torch.Tensor:
    """(h − h_ref)² (m²); give a negative weight."""
    return (env.s.root_pos[:, 2] - env.ref("root_pos")[:, 2]).square()


@reward
def foot_slip(env) -> torch.Tensor:
    """Σ_feet contact · ‖v_foot,xy‖²."""
    k = env.num_feet
    return (env.s.feet_contact.float() * env.s.points_vel_w[:, :k, :2].square().sum(-1)).sum(-1)


@reward
def near_ground_slip(env, sigma: float = 0.025, speed_offset: float = 0.0) -> torch.Tensor:
    """Σ_feet exp(−(h/σ)²) · (‖v_xy‖ − c) (m/s): h = the foot's sole above the floor (m), v_xy its horizontal world
    speed, c = ``speed_offset`` (m/s). Table 2's foot slip made a reward (give a negative weight): it counts every
    foot near the floor, touching or not, so a foot lowers it by stopping or by lifting clear of ``sigma``, never
    by gliding a few millimetres up (``foot_slip`` counts touching feet only). Table 13 has no such term.

    The metric is a mean over near-ground feet, so lifting a foot clear does not lower it; with c = 0 it lowers
    this term. c > 0 is the metric's own trade: the sum is ≤ 0 exactly when the near-ground feet's
    (kernel-weighted) mean speed is ≤ c, so a foot planted still near the floor earns c and one gliding faster
    than c costs. recipes/go2_locomotion.yaml uses c = 0.1 at weight −0.5 with kp 40 / kd 1; with the authors' Go2
    gains, or on Yuna, c = 0 did not help (docs/tracking.md, "Reading foot slip")."""
    return (_near_floor(env, sigma) * (_foot_speeds(env) - speed_offset)).sum(-1)


@reward
def stance_slip(env) -> torch.Tensor:
    """Σ_feet c_ref · ‖v_xy‖ (m/s): the horizontal world speed of each foot the reference plants (its contact
    schedule, foot point under the library's ``contact_height``), touching the floor or not; give a negative
    weight. ``foot_slip`` gates the speed by the sensor's contact and ``near_ground_slip`` by the foot's height,
    so a teacher escapes both by hovering its feet; here only stepping when the reference steps is free. Meant
    for references whose feet are planted (``restep:``, docs/corrector.md). Table 13 has no such term."""
    return (env.ref("contact").float() * _foot_speeds(env)).sum(-1)


@reward
def swing_skim(env, sigma: float = 0.025) -> torch.Tensor:
    """Σ_feet (1 − c_ref) · exp(−(h/σ)²) · ‖v_xy‖ (m/s): the horizontal speed of each foot the reference swings
    (its contact schedule off) while the foot is near the floor (h = its sole's height, m); give a negative
    weight. ``stance_slip``'s other half: a foot skimming the floor at lift-off or touch-down costs, one that
    lifts as it moves does not, and feet the reference plants pay nothing here (``near_ground_slip`` counts
    them too, which taught the Yuna teachers to lift them). Table 13 has no such term."""
    return ((~env.ref("contact")).float() * _near_floor(env, sigma) * _foot_speeds(env)).sum(-1)


@reward
def impact(env) -> torch.Tensor:
    """Σ_feet touchdown · v_z² (the foot's vertical speed just before touching down)."""
    k = env.num_feet
    touchdown = env.s.feet_contact & ~env.s.feet_contact_prev
    return (touchdown.float() * env.s.points_vel_prev_w[:, :k, 2].square()).sum(-1)


@reward
def airborne(env) -> torch.Tensor:
    """1 when no foot touches the ground while the reference has a foot down."""
    return ((~env.s.feet_contact).all(-1) & env.ref("contact").any(-1)).float()


@reward
def contact_match(env) -> torch.Tensor:
    """Fraction of feet whose contact state (sensor, 0/1) equals the reference's (foot point under the library's
    ``contact_height``): a foot the reference lifts must leave the floor, one it plants must touch it — the
    reference's contact schedule, which the imitation kernels leave to a few centimetres of foot height. Table 13
    has no such term and no recipe uses it."""
    return (env.s.feet_contact == env.ref("contact")).float().mean(-1)


@reward
def undesired_contacts(env) -> torch.Tensor:
    """Number of undesired-contact bodies touching something."""
    return env.s.bad_contact.float().sum(-1)


@reward
def ang_vel_xy(env) -> torch.Tensor:
    return env.s.ang_vel_b[:, :2].square().sum(-1)


@reward
def joint_acc(env, joints=None) -> torch.Tensor:
    j = env.joint_ids(joints)
    return ((env.s.qd[:, j] - env.s.qd_prev[:, j]) / env.control_dt).square().sum(-1)


@reward
def joint_torque_l2(env, joints=None) -> torch.Tensor:
    j = env.joint_ids(joints)
    return env.s.torque[:, j].square().sum(-1)


@reward
def action_rate(env, joints=None) -> torch.Tensor:
    j = env.joint_ids(joints)
    return (env.s.action[:, j] - env.s.action_prev[:, j]).square().sum(-1)


@reward
def action_smoothness(env, joints=None) -> torch.Tensor:
    j = env.joint_ids(joints)
    return (env.s.action[:, j] - 2 * env.s.action_prev[:, j] + env.s.action_prev2[:, j]).square().sum(-1)


@reward
def joint_limits(env, joints=None, soft: float = 0.9) -> torch.Tensor:
    """Σ distance (rad) beyond ``soft`` × the joint range (centred)."""
    j = env.joint_ids(joints)
    lo, hi = env.joint_limits[j, 0], env.joint_limits[j, 1]
    mid, half = (lo + hi) / 2, (hi - lo) / 2 * soft
    q = env.s.q[:, j]
    return ((mid - half - q).clamp_min(0) + (q - mid - half).clamp_min(0)).sum(-1)


@reward
def default_pose(env, joints=None) -> torch.Tensor:
    j = env.joint_ids(joints)
    return (env.s.q[:, j] - env.default_pose[j]).square().sum(-1)


@reward
def leg_distance(env, min_distance: float = 0.1) -> torch.Tensor:
    """Σ over foot pairs of how much closer than ``min_distance`` (m, xy) they are."""
    p = env.s.points_w[:, : env.num_feet, :2]
    d = torch.cdist(p, p)
    k = env.num_feet
    iu = torch.triu_indices(k, k, 1)
    return (min_distance - d[:, iu[0], iu[1]]).clamp_min(0).sum(-1)


@reward
def foot_contact_force(env, max_force: float = 300.0) -> torch.Tensor:
    """Σ_feet force above ``max_force`` (N)."""
    return (env.s.feet_force - max_force).clamp_min(0).sum(-1)


@reward
def alive(env) -> torch.Tensor:
    return torch.ones(env.batch_size[0])


# ----------------------------------------------------------------------------------------- terminations
@termination
def base_height(env, threshold: float = 0.25) -> torch.Tensor:
    """|h − h_ref| > threshold (m)."""
    return (env.s.root_pos[:, 2] - env.ref("root_pos")[:, 2]).abs() > threshold


@termination
def orientation(env, threshold: float = 0.8) -> torch.Tensor:
    """‖g_b − g_ref‖ > threshold (projected-gravity difference, ≈ tilt error in rad for small angles)."""
    return (env.s.gravity_b - env.ref("gravity_b")).norm(dim=-1) > threshold


@termination
def undesired_contact(env) -> torch.Tensor:
    """Any undesired-contact body touches something."""
    return env.s.bad_contact.any(-1)


@termination
def root_drift(env, threshold: float = 1.0) -> torch.Tensor:
    """Root xy farther than ``threshold`` (m) from the reference's."""
    return (env.s.root_pos[:, :2] - env.ref("root_pos")[:, :2]).norm(dim=-1) > threshold
