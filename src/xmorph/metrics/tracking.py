"""Tracking quality of an executed motion against its reference (the paper's Table 2); see ``docs/metrics.md``.

Both clips are of the same robot, length and frame rate, frame t of one paired with frame t of the other.
Over the measured window W (the clip minus ``skip_start_s`` and ``skip_end_s``):

    joint_mae           mean over W × joints of |q_exe − q_ref|                              deg
    root_vel_rmse       sqrt(mean over W of ‖v_exe − v_ref‖²), v in each clip's own heading
                        frame, xy only (xyz with ``include_vertical_velocity``)                m/s
    yaw_rate_rmse       sqrt(mean over W of (ω_exe − ω_ref)²)                                rad/s
    base_height_std     population std over W of the base height error z_exe − z_ref          cm
    foot_slip           mean horizontal speed of the executed clip's near-ground feet         cm/s

Extra keys: ``base_height_err_mean`` (cm; the constant part the std leaves out),
``base_height_std_executed`` (cm; std of the executed base height itself), and ``near_ground_share`` /
``ref_near_ground_share``: the fraction of the executed / reference foot samples under the near-ground gate
that ``foot_slip`` counts. A tracker that drags its feet scores every swing as slip; these two say whether it
does (a stepping reference keeps its feet near the ground about 60–80 % of the time). ``foot_slip_soft``
(cm/s): the executed feet's horizontal speed weighted by the paper authors' soft contact weight
exp(−(h/σ)²) (their skating loss), h ≥ 0 the foot *point*'s height above the ground with no radius subtracted,
σ = ``soft_contact_sigma``; a planted Go2 foot (point 2.2 cm up) weighs 0.46, one 1 cm higher 0.19.
``root_speed`` / ``ref_root_speed`` (m/s): the executed / reference root's mean horizontal speed, which says
whether a tracker that fell behind (``root_drift``) walked too slowly or not at all. ``touching_share`` and
``foot_slip_touching`` (cm/s): the share of executed foot samples whose sole is at most ``touch_height`` up,
and their mean horizontal speed — a foot sliding on the floor, where ``foot_slip`` also counts low swings.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from xmorph.metrics.common import foot_track, local_root_velocity, mean, yaw_rate
from xmorph.metrics.params import MetricsError, TrackingMetricParams
from xmorph.motion.clip import MotionClip

TRACKING_UNITS = {
    "joint_mae": "deg", "root_vel_rmse": "m/s", "yaw_rate_rmse": "rad/s", "base_height_std": "cm", "foot_slip": "cm/s",
    "base_height_err_mean": "cm", "base_height_std_executed": "cm", "foot_slip_soft": "cm/s",
    "root_speed": "m/s", "ref_root_speed": "m/s", "foot_slip_touching": "cm/s",
}
FPS_TOLERANCE = 1e-6


def check_pair(reference: MotionClip, executed: MotionClip, spec) -> None:
    """Raise :class:`MetricsError` unless the two clips can be compared frame by frame on ``spec``."""
    reference.check_robot(spec, "reference")
    executed.check_robot(spec, "executed")
    if reference.num_frames != executed.num_frames:
        raise MetricsError(f"reference has {reference.num_frames} frames, executed {executed.num_frames}: "
                           "tracking metrics pair frame t with frame t — cut or resample them to the same length")
    if abs(reference.fps - executed.fps) > FPS_TOLERANCE:
        raise MetricsError(f"reference is {reference.fps:g} fps, executed {executed.fps:g} fps — resample one of them")


def measured_window(num_frames: int, fps: float, params: TrackingMetricParams) -> slice:
    """Frames kept after removing the startup and shutdown buffers."""
    start = int(round(params.skip_start_s * fps))
    stop = num_frames - int(round(params.skip_end_s * fps))
    if stop - start < 1:
        raise MetricsError(f"skip_start_s={params.skip_start_s} and skip_end_s={params.skip_end_s} leave no frame of "
                           f"{num_frames} at {fps:g} fps")
    return slice(start, stop)


def rmse(error: torch.Tensor) -> float:
    """sqrt(mean over frames of ‖error_t‖²) for [T] or [T, D] errors."""
    squared = error**2 if error.ndim == 1 else (error**2).sum(dim=-1)
    return math.sqrt(float(squared.mean()))


def tracking_metrics(reference: MotionClip, executed: MotionClip, spec,
                     params: TrackingMetricParams | None = None) -> dict[str, float]:
    """Tracking quality of ``executed`` against ``reference`` on robot ``spec`` (units in :data:`TRACKING_UNITS`)."""
    params = params or TrackingMetricParams()
    check_pair(reference, executed, spec)
    w = measured_window(reference.num_frames, reference.fps, params)

    joint_error = (executed.joint_pos.double() - reference.joint_pos.double())[w]          # [W, n] rad
    axes = 3 if params.include_vertical_velocity else 2
    executed_velocity, reference_velocity = local_root_velocity(executed)[w], local_root_velocity(reference)[w]
    velocity_error = (executed_velocity - reference_velocity)[:, :axes]                     # [W, axes] m/s
    yaw_rate_error = (yaw_rate(executed) - yaw_rate(reference))[w]                          # [W] rad/s
    executed_height = executed.root_pos.double()[w, 2]
    height_error = executed_height - reference.root_pos.double()[w, 2]                       # [W] m
    feet = foot_track(executed, spec, params)
    near_ground_speed = feet.speed[w][feet.near_ground[w]]                                   # m/s
    touching = feet.height[w] <= params.touch_height                                         # [W, K] bool
    reference_near_ground = foot_track(reference, spec, params).near_ground[w]               # [W, K] bool
    contact_weight = torch.exp(-(feet.point_height[w].clamp(min=0.0) / params.soft_contact_sigma) ** 2)   # [W, K]

    cm = 100.0
    return {
        "joint_mae": math.degrees(float(joint_error.abs().mean())),
        "root_vel_rmse": rmse(velocity_error),
        "yaw_rate_rmse": rmse(yaw_rate_error),
        "base_height_std": cm * float(height_error.std(correction=0)),
        "foot_slip": cm * mean(near_ground_speed.numpy().astype(np.float64)),
        "base_height_err_mean": cm * float(height_error.mean()),
        "base_height_std_executed": cm * float(executed_height.std(correction=0)),
        "foot_slip_soft": cm * float((contact_weight * feet.speed[w]).sum() / contact_weight.sum().clamp(min=1e-12)),
        "near_ground_share": float(feet.near_ground[w].double().mean()),
        "ref_near_ground_share": float(reference_near_ground.double().mean()),
        "root_speed": float(executed_velocity[:, :2].norm(dim=-1).mean()),
        "ref_root_speed": float(reference_velocity[:, :2].norm(dim=-1).mean()),
        "touching_share": float(touching.double().mean()),
        "foot_slip_touching": cm * mean(feet.speed[w][touching].numpy().astype(np.float64)),
        "frames": w.stop - w.start,
    }


def joint_errors(pairs: list[tuple[MotionClip, MotionClip]], spec,
                 params: TrackingMetricParams | None = None) -> dict[str, dict[str, float]]:
    """Per joint of ``spec``, over the measured windows of every (reference, executed) pair pooled frame by frame:
    ``{joint: {"mae": mean |q_exe − q_ref|, "bias": mean (q_exe − q_ref)}}`` in degrees. A bias as large as the
    MAE is a posture held off the reference (a policy that never corrects it), not noise around it."""
    params = params or TrackingMetricParams()
    errors = []
    for reference, executed in pairs:
        check_pair(reference, executed, spec)
        w = measured_window(reference.num_frames, reference.fps, params)
        errors.append((executed.joint_pos.double() - reference.joint_pos.double())[w])   # [W, n] rad
    if not errors:
        raise MetricsError("joint_errors: no clip to measure")
    e = torch.rad2deg(torch.cat(errors))
    return {name: {"mae": float(e[:, j].abs().mean()), "bias": float(e[:, j].mean())}
            for j, name in enumerate(spec.joint_names)}


__all__ = ["TRACKING_UNITS", "TrackingMetricParams", "check_pair", "joint_errors", "measured_window", "rmse",
           "tracking_metrics"]
