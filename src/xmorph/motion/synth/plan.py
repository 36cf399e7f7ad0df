"""Command schedules → per-frame root poses, contact schedules and point targets.

A schedule is a list of :class:`Segment` (duration, gait or standing, body-frame velocity command, body
pose offsets, limb tasks). Commands change smoothly between segments (quintic blends, no steps); the
velocity ramps lie inside the moving segment so that standing feet never drag. The root trajectory is the
integral of the command; stance feet are planted in the world at the Raibert foothold (the contact's
default position under the body at mid-stance), swing feet follow a cycloid from lift-off to touchdown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from xmorph.errors import XMorphError, closest
from xmorph.motion.synth.gaits import get_gait

BLEND = 0.6           # s, command blend time between segments
MIN_SWING = 0.55      # swings shorter than this fraction of the gait's swing time are merged into stance
LIFT = 0.12          # fraction of a swing at each end spent lifting / landing vertically
BODY_KEYS = ("dx", "dy", "dz", "roll", "pitch", "yaw")


@dataclass
class LimbTask:
    """Move manipulator ``limb`` during a segment.

    ``mode``: ``raise`` (to ``offset`` from its default position, base frame, then hold), ``wave``
    (raise, then oscillate ``amplitude`` m along ``axis`` at ``frequency`` Hz), ``reach`` (to ``offset``).
    A foot-limb leaves the ground for the segment (the other feet support).
    """

    limb: str
    mode: str = "raise"
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    amplitude: float = 0.0
    frequency: float = 1.0
    axis: tuple[float, float, float] = (0.0, 1.0, 0.0)
    ramp: float = 0.8


@dataclass
class Segment:
    duration: float
    gait: str | None = None            # None: standing (all feet planted)
    vx: float = 0.0                     # m/s, body frame
    vy: float = 0.0
    yaw_rate: float = 0.0               # rad/s
    dx: float = 0.0                     # m, body offsets relative to the locomotion frame
    dy: float = 0.0
    dz: float = 0.0                     # m, height relative to nominal
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    sway: dict = field(default_factory=dict)   # {key: amplitude} oscillation of body offsets; 'frequency' Hz
    limbs: list[LimbTask] = field(default_factory=list)
    swing_height: float | None = None   # m
    period: float | None = None         # s, gait cycle


@dataclass
class Plan:
    """Per-frame arrays of a compiled schedule (T frames)."""

    t: np.ndarray                 # [T] s
    frame: np.ndarray             # [T, 3] locomotion frame x, y, yaw
    cmd: np.ndarray               # [T, 3] commanded vx, vy (body frame), yaw rate
    body: np.ndarray              # [T, 6] dx, dy, dz, roll, pitch, yaw offsets
    stance: np.ndarray            # [T, C] bool
    targets: np.ndarray           # [T, P, 3] world targets
    weights: np.ndarray           # [T, P]
    moving: np.ndarray            # [T] bool: a gait segment with a non-zero command
    clamps: list[str]


def smoothstep(u: np.ndarray) -> np.ndarray:
    u = np.clip(u, 0.0, 1.0)
    return u * u * u * (10 - 15 * u + 6 * u * u)


def swing_progress(u: np.ndarray) -> np.ndarray:
    """Horizontal share [0, 1] of a swing's way at swing time ``u`` ∈ [0, 1]: a cycloid, after lifting (and
    before landing) vertically for :data:`LIFT` of the swing at each end."""
    uh = np.clip((u - LIFT) / (1 - 2 * LIFT), 0.0, 1.0)
    return uh - np.sin(2 * np.pi * uh) / (2 * np.pi)


def swing_lift(u: np.ndarray) -> np.ndarray:
    """Height of a swing foot at swing time ``u`` ∈ [0, 1] as a share of the swing height (0 at both ends)."""
    return (1 - np.cos(2 * np.pi * u)) / 2


def _rot_z(yaw: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def euler_matrix(yaw, pitch, roll) -> np.ndarray:
    """[T] angles → [T, 3, 3], R = Rz Ry Rx."""
    cy, sy, cp, sp, cr, sr = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
        np.stack([-sp, cp * sr, cp * cr], -1)], -2)


def clamp_segment(seg: Segment, morph, clamps: list[str], where: str) -> None:
    """Clamp a segment's command to what the robot reaches (stride, lateral step, height, tilt); record it."""
    reach = morph.reach
    lo, hi = reach["height_min"], reach["height_max"]
    if not lo <= seg.dz <= hi:
        new = float(np.clip(seg.dz, lo, hi))
        clamps.append(f"{where}: body height offset {seg.dz:+.3f} m clamped to {new:+.3f} m "
                      f"(reachable {lo:+.3f} … {hi:+.3f} m)")
        seg.dz = new
    for key in ("roll", "pitch"):
        v = getattr(seg, key)
        if abs(v) > 0.4:
            clamps.append(f"{where}: {key} {v:+.2f} rad clamped to ±0.40 rad")
            setattr(seg, key, float(np.clip(v, -0.4, 0.4)))
    if seg.gait is None:
        if seg.vx or seg.vy or seg.yaw_rate:
            raise XMorphError(f"{where}: a standing segment cannot move (vx, vy, yaw_rate must be 0) — give a gait")
        return
    gait = get_gait(seg.gait, morph)
    if seg.dz > 0.3 * hi:   # raised bodies leave the swing leg no room
        clamps.append(f"{where}: body height offset {seg.dz:+.3f} m clamped to {0.3 * hi:+.3f} m while stepping")
        seg.dz = 0.3 * hi
    period = seg.period or gait.period * reach["period"]
    duty = gait.duty(morph.rows)
    stance_time = duty * period
    shrink = 1.0 - max(seg.dz, 0.0) / max(hi, 1e-9)
    fx, fy = reach["foot_x"] * shrink, reach["foot_y"] * shrink
    if fy < 1e-3 and (abs(seg.vy) > 1e-9 or abs(seg.yaw_rate) > 1e-9):
        clamps.append(f"{where}: lateral velocity {seg.vy:+.2f} m/s and yaw rate {seg.yaw_rate:+.2f} rad/s clamped to "
                      f"0 (the legs of {morph.spec.name!r} cannot step sideways)")
        seg.vy = seg.yaw_rate = 0.0
    scale = 1.0
    for c in morph.contacts:
        x, y = c.default[: len(c.feet), :2].mean(0)
        hx, hy = seg.vx - seg.yaw_rate * y, seg.vy + seg.yaw_rate * x
        sx, sy = abs(hx) * stance_time / 2, abs(hy) * stance_time / 2
        need = math.hypot(sx / max(fx, 1e-9), sy / max(fy, 1e-9)) if fy >= 1e-3 else sx / max(fx, 1e-9)
        if need > 1:
            scale = min(scale, 1 / need)
    if scale < 1:
        old = (seg.vx, seg.vy, seg.yaw_rate)
        seg.vx, seg.vy, seg.yaw_rate = (v * scale for v in old)
        clamps.append(f"{where}: command (vx {old[0]:+.2f} m/s, vy {old[1]:+.2f} m/s, yaw rate {old[2]:+.2f} rad/s) "
                      f"beyond the stride limit of {morph.spec.name!r} ({2 * fx:.3f} m per stance at {seg.gait}) — "
                      f"clamped to ({seg.vx:+.2f}, {seg.vy:+.2f}, {seg.yaw_rate:+.2f})")


def max_speed(morph, gait_name: str, axis: int = 0) -> float:
    """Largest steady forward (axis 0) / lateral (1) speed (m/s) or yaw rate (axis 2, rad/s) for a gait."""
    get_gait(gait_name, morph)
    seg = Segment(1.0, gait_name, vx=10.0 * (axis == 0), vy=10.0 * (axis == 1), yaw_rate=10.0 * (axis == 2))
    clamp_segment(seg, morph, [], "")
    return abs([seg.vx, seg.vy, seg.yaw_rate][axis])


def _channel(segments: list[Segment], t: np.ndarray, key: str, starts: np.ndarray, velocity: bool) -> np.ndarray:
    values = [getattr(s, key) for s in segments]
    out = np.full_like(t, values[0], dtype=np.float64)
    for k in range(1, len(segments)):
        delta = values[k] - values[k - 1]
        if delta == 0:
            continue
        tb = starts[k]
        if velocity and segments[k].gait is None and segments[k - 1].gait is not None:
            w = min(BLEND, segments[k - 1].duration)
            a = tb - w
        else:
            w = min(BLEND, segments[k].duration)
            a = tb
        out += delta * smoothstep((t - a) / max(w, 1e-6))
    return out


def compile_plan(segments: list[Segment], morph, fps: float, swing_scale: float = 1.0) -> Plan:
    """Per-frame root frame, body offsets, contact schedule and world targets of a schedule."""
    if not segments:
        raise XMorphError("empty schedule: give at least one segment")
    clamps: list[str] = []
    for i, seg in enumerate(segments):
        if seg.duration <= 0:
            raise XMorphError(f"segment {i}: duration {seg.duration} s must be > 0")
        clamp_segment(seg, morph, clamps, f"segment {i} ({seg.gait or 'stand'})")
    durations = np.array([s.duration for s in segments])
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    total = float(durations.sum())
    frames = int(round(total * fps)) + 1
    t = np.arange(frames) / fps
    seg_of = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segments) - 1)
    cmd = np.stack([_channel(segments, t, k, starts, True) for k in ("vx", "vy", "yaw_rate")], -1)
    body = np.stack([_channel(segments, t, k, starts, False) for k in BODY_KEYS], -1)
    # sway: oscillations with a smooth envelope over their segment
    for k, seg in enumerate(segments):
        if not seg.sway:
            continue
        freq = seg.sway.get("frequency", 0.5)
        local = t - starts[k]
        inside = (local >= 0) & (local <= seg.duration)
        ramp = min(1.0, seg.duration / 3)
        env = smoothstep(local / ramp) * smoothstep((seg.duration - local) / ramp) * inside
        for j, key in enumerate(BODY_KEYS):
            amp = seg.sway.get(key, 0.0)
            if amp:
                phase = seg.sway.get(f"{key}_phase", 0.0)
                body[:, j] += amp * env * np.sin(2 * np.pi * freq * local + phase)
    # integrate the locomotion frame (trapezoid on yaw, midpoint on position)
    dt = 1.0 / fps
    yaw = np.concatenate([[0.0], np.cumsum((cmd[1:, 2] + cmd[:-1, 2]) / 2 * dt)])
    v_world = np.einsum("tij,tj->ti", _rot_z(yaw), cmd[:, :2])
    xy = np.concatenate([[[0.0, 0.0]], np.cumsum((v_world[1:] + v_world[:-1]) / 2 * dt, axis=0)])
    frame = np.concatenate([xy, yaw[:, None]], -1)
    stance, swing_info = contact_schedule(segments, morph, t, seg_of, starts)
    lifted = _limb_windows(segments, morph, t, starts)
    for c, window in lifted.items():
        stance[:, c] &= ~window
    targets, weights = point_targets(segments, morph, t, frame, body, stance, swing_info, lifted, starts, swing_scale)
    moving = np.array([segments[s].gait is not None for s in seg_of]) & (np.abs(cmd).sum(-1) > 1e-6)
    return Plan(t=t, frame=frame, cmd=cmd, body=body, stance=stance, targets=targets, weights=weights,
                moving=moving, clamps=clamps)


def contact_schedule(segments, morph, t, seg_of, starts):
    """[T, C] stance flags and per-frame (swing height, nominal swing time) from the gait clocks.

    ``t`` [T] frame times (s), ``seg_of`` [T] each frame's segment index, ``starts`` [S] segment start times (s).
    """
    n_c = len(morph.contacts)
    stance = np.ones((len(t), n_c), dtype=bool)
    swing_h = np.zeros(len(t))
    swing_t = np.ones(len(t))
    clock_start = None
    for k, seg in enumerate(segments):
        idx = seg_of == k
        if seg.gait is None:
            clock_start = None
            continue
        gait = get_gait(seg.gait, morph)
        period = seg.period or gait.period * morph.reach["period"]
        duty = gait.duty(morph.rows)
        if clock_start is None:
            clock_start = (starts[k], 0.0)
        t0, phase0 = clock_start
        phase = phase0 + (t[idx] - t0) / period
        for ci, c in enumerate(morph.contacts):
            ph = (phase + gait.offset(c.side, c.row, morph.rows)) % 1.0
            stance[idx, ci] = ph < duty
        clock_start = (starts[k] + seg.duration, phase0 + seg.duration / period)
        swing_h[idx] = seg.swing_height if seg.swing_height is not None else morph.reach["swing_height"]
        swing_t[idx] = (1 - duty) * period
    # a swing cut short (by a change of gait or a stop) is lengthened to the gait's swing time, so that the
    # foot still lifts off and lands at its footholds (merging it into stance would drag the foot)
    dt = t[1] - t[0] if len(t) > 1 else 1.0
    for ci in range(n_c):
        col = stance[:, ci]
        for a, b in true_runs(~col):
            if (b - a) * dt < MIN_SWING * swing_t[a]:
                need = int(round(swing_t[a] / dt))
                col[a:min(len(t), a + need)] = False
                if swing_h[a] == 0:
                    swing_h[a:a + need] = swing_h[a - 1] if a > 0 else swing_h[a]
    return stance, (swing_h, swing_t)


def true_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index ranges where ``mask`` is true."""
    padded = np.concatenate([[False], mask, [False]])
    d = np.diff(padded.astype(np.int8))
    return list(zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]))


def _limb_windows(segments, morph, t, starts) -> dict[int, np.ndarray]:
    """Contact index → [T] bool: lifted as a manipulator."""
    out: dict[int, np.ndarray] = {}
    names = {m.name: m for m in morph.manipulators}
    for k, seg in enumerate(segments):
        for task in seg.limbs:
            m = names.get(task.limb)
            if m is None:
                raise XMorphError(f"unknown limb {task.limb!r} for robot {morph.spec.name!r} — "
                                  f"{closest(task.limb, list(names))}")
            if m.contact is not None:
                w = out.setdefault(m.contact, np.zeros(len(t), dtype=bool))
                w |= (t >= starts[k]) & (t < starts[k] + seg.duration)
    return out


def _frame_apply(frame: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Locomotion frame [T, 3] (x, y, yaw) applied to base-frame points [k, 3] → [T, k, 3] (z kept)."""
    rz = _rot_z(frame[:, 2])
    xy = np.einsum("tij,kj->tki", rz, local[:, :2]) + frame[:, None, :2]
    return np.concatenate([xy, np.broadcast_to(local[None, :, 2:], (len(frame), len(local), 1))], -1)


def root_pose(plan_frame: np.ndarray, body: np.ndarray, nominal: float) -> tuple[np.ndarray, np.ndarray]:
    """Root position [T, 3] and rotation [T, 3, 3] from the locomotion frame and body offsets."""
    rz = _rot_z(plan_frame[:, 2])
    xy = plan_frame[:, :2] + np.einsum("tij,tj->ti", rz, body[:, :2])
    pos = np.concatenate([xy, (nominal + body[:, 2])[:, None]], -1)
    rot = euler_matrix(plan_frame[:, 2] + body[:, 5], body[:, 4], body[:, 3])
    return pos, rot


def point_targets(segments, morph, t, frame, body, stance, swing_info, lifted, starts, swing_scale):
    """World targets [T, P, 3] and weights [T, P] of every point: stance feet at the foothold of the
    locomotion ``frame`` [T, 3] (x, y, yaw) at mid-stance, swing feet on a cycloid, then limb tasks."""
    swing_h, swing_t = swing_info
    T, P = len(t), len(morph.points)
    targets = np.zeros((T, P, 3))
    weights = np.zeros((T, P))
    for ci, c in enumerate(morph.contacts):
        local = c.default.copy()
        local[:, 2] = morph.stance_height[c.index]
        col = stance[:, ci]
        # foothold of each stance run: the frame at mid-stance
        runs = true_runs(col)
        anchor = np.zeros((T, 3))  # x, y, yaw of the contact's placement frame
        for a, b in runs:
            mid = (a + b - 1) // 2
            if a == 0:
                mid = 0 if b < T else mid
            anchor[a:b] = frame[mid]
        lift = lifted.get(ci)
        for a, b in true_runs(~col):
            start = anchor[a - 1] if a > 0 else frame[0]
            end = anchor[b] if b < T else frame[T - 1]
            s = swing_progress((np.arange(a, b) - (a - 1)) / (b - a + 1))
            d_yaw = (end[2] - start[2] + np.pi) % (2 * np.pi) - np.pi
            anchor[a:b, :2] = start[:2] + s[:, None] * (end[:2] - start[:2])
            anchor[a:b, 2] = start[2] + s * d_yaw
        pts = _frame_apply(anchor, local)                                     # [T, k, 3]
        # swing height (not for lifted limbs: their targets come from the limb task)
        height = np.zeros(T)
        for a, b in true_runs(~col):
            if lift is not None and lift[a]:
                continue
            height[a:b] = swing_scale * swing_h[a] * swing_lift((np.arange(a, b) - (a - 1)) / (b - a + 1))
        pts[:, :, 2] += height[:, None]
        targets[:, c.index] = pts
        weights[:, c.index] = 1.0
    _limb_targets(segments, morph, t, frame, body, starts, targets, weights, stance)
    _arm_swing(morph, frame, body, targets, weights)
    return targets, weights


ARM_SWING = 0.6   # hand travel per foot travel (opposite phase), bipeds


def _arm_swing(morph, frame, body, targets, weights) -> None:
    """Bipeds swing their free arms against the same-side leg: the hand moves back as the foot moves forward."""
    if len(morph.contacts) != 2:
        return
    nominal = morph.spec.nominal_base_height
    root_p, root_r = root_pose(frame, body, nominal)
    c, s = np.cos(frame[:, 2]), np.sin(frame[:, 2])
    for m in morph.manipulators:
        if m.contact is not None:
            continue
        contact = next((k for k in morph.contacts if k.side == m.side), None)
        if contact is None:
            continue
        rel = targets[:, contact.feet].mean(1)[:, :2] - frame[:, :2]
        forward = c * rel[:, 0] + s * rel[:, 1] - contact.default[: len(contact.feet), 0].mean()
        free = weights[:, m.point] == 0
        local = (m.default - np.array([0.0, 0.0, nominal]))[None].repeat(len(frame), 0)
        local[:, 0] -= ARM_SWING * forward
        goal = np.einsum("tij,tj->ti", root_r, local) + root_p
        targets[free, m.point] = goal[free]
        weights[free, m.point] = 0.3


def _limb_targets(segments, morph, t, frame, body, starts, targets, weights, stance):
    names = {m.name: m for m in morph.manipulators}
    nominal = morph.spec.nominal_base_height
    root_p, root_r = root_pose(frame, body, nominal)
    for k, seg in enumerate(segments):
        for task in seg.limbs:
            m = names[task.limb]
            local = t - starts[k]
            inside = (local >= 0) & (local < seg.duration)
            idx = np.nonzero(inside)[0]
            if not len(idx):
                continue
            lt = local[idx]
            ramp = min(task.ramp, seg.duration / 2.5)
            env = smoothstep(lt / ramp) * smoothstep((seg.duration - lt) / ramp)
            goal_base = m.default + np.asarray(task.offset, dtype=np.float64)
            goal_base = goal_base - np.array([0.0, 0.0, nominal])        # relative to the root (default pose)
            osc = np.zeros((len(idx), 3))
            if task.mode == "wave" and task.amplitude:
                inner = smoothstep((lt - ramp) / (ramp / 2)) * smoothstep((seg.duration - ramp - lt) / (ramp / 2))
                osc = (task.amplitude * inner * np.sin(2 * np.pi * task.frequency * (lt - ramp)))[:, None] * \
                    np.asarray(task.axis, dtype=np.float64)[None]
            goal_world = np.einsum("tij,tj->ti", root_r[idx], goal_base[None] + osc) + root_p[idx]
            start_world = targets[idx, m.point] if m.contact is not None else \
                np.einsum("tij,j->ti", root_r[idx], m.default - np.array([0, 0, nominal])) + root_p[idx]
            if m.contact is not None:
                # lift straight up first, then move toward the goal
                ez = smoothstep(lt / (ramp * 0.6)) * smoothstep((seg.duration - lt) / (ramp * 0.6))
                blend = np.stack([env, env, np.maximum(env, ez)], -1)
                lift = np.zeros((len(idx), 3))
                lift[:, 2] = 0.25 * morph.reach["swing_height"] * ez * (1 - env)
                targets[idx, m.point] = start_world + blend * (goal_world - start_world) + lift
                weights[idx, m.point] = 1.0
            else:
                targets[idx, m.point] = start_world + env[:, None] * (goal_world - start_world)
                weights[idx, m.point] = np.maximum(weights[idx, m.point], np.maximum(env, 0.05))
