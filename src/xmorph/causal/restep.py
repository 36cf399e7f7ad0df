"""Causal re-stepping: plant the stance feet of a *streamed* robot reference, one frame at a time.

The offline re-stepper (:mod:`xmorph.correct.restep`) sees the whole clip: it splits it into moving and still
runs and plants each stance foot where the reference has it at mid-stance. A live stream has no future, so
:class:`StreamRestepper` runs the same gait clock on what it has seen:

* **moving**: the root's speed (or yaw rate) over the last 0.2 s is above ``move_speed`` (``move_yaw_rate``)
  for ``min_move`` s, or it moves and a planted foot would be out of reach (farther than the robot's half stride
  from where its leg stands at the default pose) by the end of a stance at that speed; the clock stops after
  ``min_still`` s without motion, once every foot that is in the air has landed;
* **settling**: standing, a planted foot that the reference's (averaged) has left by more than ``settle`` m (a streamed
  root drifts: it is integrated from predicted velocities) starts one gait cycle, in which every leg steps to
  where the reference has its foot;
* **footholds**: a foot lifts off when the clock opens its swing; it lands where the reference has its foot,
  under the root at mid-stance *if the root keeps its present velocity and yaw rate* (a constant-velocity
  prediction, updated every frame of the swing), and stays planted on the floor until its next swing. Where
  the reference has its foot is taken relative to the root and averaged over one natural gait cycle: a
  reference whose feet glide back and forth under the body has no footholds of its own, and its stance width
  and posture are what the average keeps. The cycle shortens with the
  present speed as offline, and with the stride a raised body leaves (:func:`~xmorph.correct.restep.cycle_period`);
* **held legs**: a leg whose reference foot has been above ``hold_height`` for ``hold_time`` s keeps the
  reference's joints (blended in and out over ``blend`` s), as a raised or waving limb does offline — here
  ``hold_time`` late, since a foot that has just lifted may be the first step of a walk. While more than half
  of the reference's feet are up no leg is held: that is a floating body (a streamed root too high), and its
  legs are re-stepped on the floor;
* **IK**: one whole-body IK solve per frame (:func:`~xmorph.motion.synth.ik.solve_ik`, started from the
  reference's joints as offline: started from the last frame's solution, a Yuna leg that once missed its target
  slid into the mirrored elbow branch and stayed there) puts the feet on their targets under the streamed root,
  which is kept.

So a causal re-stepped reference differs from the offline one where the offline one used the future: the first
steps of a move, a raised limb's first ``hold_time`` s, and footholds when the root changes speed during a swing.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
import torch

from xmorph.correct.restep import RestepConfig, cycle_period, restep_gait
from xmorph.interfaces.runtime import _yaw_xyzw
from xmorph.interfaces.schema import Frame
from xmorph.motion.synth.core import single_thread
from xmorph.motion.synth.gaits import get_gait
from xmorph.motion.synth.ik import solve_ik
from xmorph.motion.synth.kinematics import DTYPE
from xmorph.motion.synth.plan import swing_lift, swing_progress

VELOCITY_WINDOW_S = 0.2      # the root velocity is the mean over this much of the past
IK_ITERATIONS = 10           # per frame, started from the reference's joints
IK_TOL = 1e-4                # m: a foot within 0.1 mm of its target is done
MISS_HISTORY = 10_000        # frames of IK misses kept (a live run is unbounded)
SETTLE = 0.05                # m: standing, a planted foot this far from the reference's steps (a settling cycle)


@dataclass
class _Leg:
    """One contact's state: planted (``swing`` 0) or in the air for ``swing`` of its ``frames`` swing frames."""

    planted: np.ndarray          # [k, 2] world xy of its points while in stance; the lift-off xy while swinging
    target: np.ndarray           # [k, 2] the foothold it swings to
    swing: int = 0
    frames: int = 0
    held: float = 0.0            # weight [0, 1] of the reference's joints (a raised limb)
    up_s: float = 0.0            # how long the reference has held its foot above hold_height


def _heading(xy: np.ndarray, yaw: float) -> np.ndarray:
    """World xy offsets [..., 2] rotated by ``yaw`` (rad)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]], -1)


class StreamRestepper:
    """Re-steps a robot reference stream frame by frame (see the module docstring).

    ``spec``: the robot spec; ``fps``: the stream's frame rate; ``cfg``: the recipe's ``restep:`` section (the
    same settings the offline references were re-stepped with). ``step(frame)`` takes a robot reference
    :class:`~xmorph.interfaces.schema.Frame` (root position m, root quaternion x, y, z, w, joints rad) and returns it
    with re-stepped joints; the root is unchanged. A stream time jump (back, or forward by more than
    ``restart_after_s``) resets the state. ``settle`` (m): see the module docstring.
    """

    def __init__(self, spec, fps: float, cfg: RestepConfig | None = None, restart_after_s: float = 1.0,
                 settle: float = SETTLE):
        self.spec, self.fps, self.dt = spec, float(fps), 1.0 / float(fps)
        self.cfg = cfg or RestepConfig()
        self.morph, self.gait = restep_gait(spec, self.cfg)
        g = get_gait(self.gait, self.morph)
        self.duty = g.duty(self.morph.rows)
        self.offsets = [g.offset(c.side, c.row, self.morph.rows) for c in self.morph.contacts]
        self.reach_xy = self.morph.reach["foot_x"]
        self.average_s = g.period * self.morph.reach["period"]      # the natural gait cycle (s)
        self.swing_height = self.cfg.swing_height if self.cfg.swing_height is not None else self.morph.reach["swing_height"]
        self.limits = torch.tensor(spec.joint_limits, dtype=DTYPE)
        self.weights = torch.zeros(1, len(self.morph.points), dtype=DTYPE)
        for c in self.morph.contacts:
            self.weights[0, c.index] = 1.0
        self.restart_after_s, self.settle = restart_after_s, settle
        self.ik_miss_mm: deque = deque(maxlen=MISS_HISTORY)    # the IK's worst foot miss (mm) of recent frames
        self.reset()

    def reset(self) -> None:
        """Forget the stream: the next frame plants every foot where the reference has it."""
        self.legs: list[_Leg] | None = None
        self.history: deque = deque(maxlen=max(2, int(round(VELOCITY_WINDOW_S * self.fps)) + 1))
        self.phase: float | None = None     # the gait clock (cycles); None while it is stopped
        self.until = 0.0                    # the clock runs at least to this phase (one cycle from its start)
        self.period = 1.0
        self.move_s = self.still_s = 0.0
        self.last_time: float | None = None
        self.stance_local: list[np.ndarray] | None = None   # per contact [k, 2]: the reference's feet, root frame

    # -- the root
    def _root(self, frame: Frame) -> tuple[np.ndarray, float, np.ndarray, float]:
        """(root xy, yaw, heading-frame velocity [2] m/s, yaw rate rad/s) over the last VELOCITY_WINDOW_S."""
        yaw = _yaw_xyzw(frame.root_rot)
        xy = np.asarray(frame.root_pos[:2], np.float64)
        self.history.append((float(frame.timestamp), xy, yaw))
        t0, xy0, yaw0 = self.history[0]
        span = float(frame.timestamp) - t0
        if span <= 0:
            return xy, yaw, np.zeros(2), 0.0
        world = (xy - xy0) / span
        turn = ((yaw - yaw0 + math.pi) % (2 * math.pi) - math.pi) / span
        return xy, yaw, _heading(world, -yaw), turn

    def _update_clock(self, speed: float, turn: float, period: float, out_of_reach: bool, drifted: bool) -> list[int]:
        """Advance the gait clock one frame at this frame's cycle ``period`` (s); the contacts whose swing it
        opens now."""
        cfg = self.cfg
        moving = speed > cfg.move_speed or abs(turn) > cfg.move_yaw_rate
        self.move_s, self.still_s = (self.move_s + self.dt, 0.0) if moving else (0.0, self.still_s + self.dt)
        airborne = any(leg.swing for leg in self.legs)
        if self.phase is None:
            if not (self.move_s >= cfg.min_move or (moving and out_of_reach) or drifted):
                return []
            self.phase, self.until, self.period = 0.0, 1.0, period
            return [ci for ci, off in enumerate(self.offsets) if off % 1.0 >= self.duty]
        stopping = self.still_s >= cfg.min_still and self.phase >= self.until
        if stopping and not airborne:
            self.phase = None
            return []
        if stopping:                               # no new swings; the ones in the air land
            return []
        self.period = period
        before, self.phase = self.phase, self.phase + self.dt / self.period
        return [ci for ci, off in enumerate(self.offsets)
                if math.floor(before + off - self.duty) < math.floor(self.phase + off - self.duty)]

    # -- one frame
    def step(self, frame: Frame) -> Frame:
        """``frame`` with re-stepped joints (a new :class:`Frame`; the root is the same)."""
        t = float(frame.timestamp)
        if self.last_time is not None and not 0 < t - self.last_time <= self.restart_after_s:
            self.reset()
        self.last_time = t
        morph, cfg, dt = self.morph, self.cfg, self.dt
        q_ref = torch.tensor(np.asarray(frame.dof_pos, np.float64), dtype=DTYPE)[None]
        pos = np.asarray(frame.root_pos, np.float64).copy()
        root_pos = torch.tensor(pos, dtype=DTYPE)[None]
        x, y, z, w = np.asarray(frame.root_rot, np.float64).tolist()
        root_rot = _matrix(w, x, y, z)
        with single_thread():
            ref_pts = morph.kin.forward(q_ref, root_pos, root_rot)[0].numpy()       # [P, 3] the reference's
        xy, yaw, vel, turn = self._root(frame)
        local = [_heading(ref_pts[c.index, :2] - xy, -yaw) for c in morph.contacts]
        if self.legs is None:
            self.legs = [_Leg(ref_pts[c.index, :2].copy(), ref_pts[c.index, :2].copy()) for c in morph.contacts]
            self.stance_local = local
        rate = min(1.0, dt / self.average_s)
        self.stance_local = [a + rate * (b - a) for a, b in zip(self.stance_local, local)]
        home = [xy + _heading(a, yaw) for a in self.stance_local]          # [k, 2] per contact, world
        speed = float(np.linalg.norm(vel))
        period = cycle_period(speed, morph, self.gait, cfg, raised=float(pos[2]) - self.spec.nominal_base_height)
        drifted = any(np.linalg.norm(leg.planted - h, axis=-1).max() > self.settle
                      for h, leg in zip(home, self.legs) if not leg.swing and not leg.held)
        lift = self._update_clock(speed, turn, period, self._out_of_reach(xy, yaw, speed * self.duty * period), drifted)

        targets = torch.tensor(morph.stance_height, dtype=DTYPE)[None, :, None].repeat(1, 1, 3)
        weights = self.weights.clone()
        ups = [bool((ref_pts[c.feet, 2] - morph.stance_height[c.feet] > cfg.hold_height).any()) for c in morph.contacts]
        floating = sum(ups) > len(ups) // 2          # most feet up: a floating body, not raised limbs
        for ci, (c, leg, up) in enumerate(zip(morph.contacts, self.legs, ups)):
            leg.up_s = leg.up_s + dt if up else 0.0
            holding = up and leg.up_s >= cfg.hold_time and not floating
            step = dt / cfg.blend if cfg.blend > 0 else 1.0
            was_held, leg.held = leg.held, float(np.clip(leg.held + (step if holding else -step), 0.0, 1.0))
            if leg.held > 0:                            # a raised limb: the reference's leg, no foot target
                leg.swing, weights[0, c.index] = 0, 0.0
                continue
            if was_held > 0:                            # just put down: planted where the reference has it
                leg.planted = ref_pts[c.index, :2].copy()
            if ci in lift and not leg.swing:
                leg.swing, leg.frames = 1, max(1, int(round((1 - self.duty) * self.period * self.fps)))
            elif leg.swing:
                leg.swing += 1
            if leg.swing > leg.frames:                  # landed
                leg.planted, leg.swing = leg.target.copy(), 0
            if leg.swing:
                ahead = (leg.frames - leg.swing) * dt + self.duty * self.period / 2    # to mid-stance (s)
                leg.target = self._foothold(self.stance_local[ci], xy, yaw, vel, turn, ahead)
                u = np.array(leg.swing / (leg.frames + 1))
                foot = leg.planted + swing_progress(u) * (leg.target - leg.planted)
                targets[0, c.index, 2] += float(self.swing_height * swing_lift(u))
            else:
                foot = leg.planted
            targets[0, c.index, :2] = torch.tensor(foot, dtype=DTYPE)

        with single_thread():
            res = solve_ik(morph.kin, root_pos, root_rot, targets, weights, q_ref, self.limits,
                           q_init=q_ref, iterations=IK_ITERATIONS, tol=IK_TOL)
        q = res.q
        for c, leg in zip(morph.contacts, self.legs):
            if leg.held > 0:
                q[0, c.joints] = (1 - leg.held) * q[0, c.joints] + leg.held * q_ref[0, c.joints]
        if (weights > 0).any():
            self.ik_miss_mm.append(1000 * float(res.error[weights > 0].max()))
        return Frame(frame.kind, frame.seq, frame.timestamp, pos, np.asarray(frame.root_rot, np.float64).copy(),
                     q[0].numpy().copy())

    def _out_of_reach(self, xy: np.ndarray, yaw: float, travel: float) -> bool:
        """Whether a planted foot would be out of reach (farther than the half stride from where its leg stands at
        the default pose) after the root travels ``travel`` m (one stance, if the clock started now)."""
        return any(np.linalg.norm(leg.planted - (xy + _heading(c.default[:, :2], yaw)), axis=-1).max()
                   > self.reach_xy - travel for c, leg in zip(self.morph.contacts, self.legs) if not leg.swing)

    def _foothold(self, local: np.ndarray, xy: np.ndarray, yaw: float, vel: np.ndarray, turn: float,
                  ahead: float) -> np.ndarray:
        """[k, 2] world xy of the root-frame points ``local`` [k, 2] in ``ahead`` s, if the root (now at ``xy``,
        ``yaw``) keeps its heading-frame velocity ``vel`` and yaw rate ``turn``."""
        future_xy = xy + _heading(vel * ahead, yaw + turn * ahead / 2)
        return future_xy + _heading(local, yaw + turn * ahead)


def _matrix(w: float, x: float, y: float, z: float) -> torch.Tensor:
    """[1, 3, 3] rotation matrix of a unit quaternion (w, x, y, z)."""
    from pytorch_kinematics.transforms import quaternion_to_matrix

    return quaternion_to_matrix(torch.tensor([[w, x, y, z]], dtype=DTYPE))


__all__ = ["StreamRestepper"]
