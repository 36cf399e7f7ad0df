"""Streaming runtime: one G1 frame in, one robot reference frame out, with the causal student.

``CausalRetargeter.reset()`` forgets the stream; ``step(frame)`` returns the robot reference for the
frame, or ``None`` when the frame is dropped. The computation is :class:`~xmorph.causal.CausalStudent`'s
single-step path (same warm start), called on tensors directly to save the TensorDict overhead; with the
stateful GRU (``recurrence: stream``) it is :class:`~xmorph.causal.model.StreamStep`: one conv column on
the newest 3 frames, one GRU cell step, the head — O(1) per frame.

Online features: c_t = [q_t | R_z(ψ_{t−1})ᵀ (p_t − p_{t−1}) / Δt | wrap(ψ_t − ψ_{t−1}) / Δt], zero root
motion on the first frame — the causal features the student was trained on (:mod:`xmorph.causal.data`).
Δt is 1/fps while frames arrive on time; after dropped frames it is the timestamp gap.

Warm start / history padding: on the first frame after a reset the source is taken to have stood still
(the 23-frame history is that frame repeated; in stream mode the GRU is run over it once) and the 2
previous outputs are the student's own output on that still history (iterated from the training mean).

Root of the output: the joint positions are the prediction (clamped to the robot's joint ranges); the
root is integrated from the predicted local velocity and yaw rate, starting at the source's first x, y
and yaw and the training references' mean start height (or the height channel if the model has one).
Without a height channel the height is integrated with a leak towards that start height,
dz/dt = v_z − (z − z_0)/τ, τ = ``height_leak_s`` (1 s, as the offline retargeter's; 0 = plain
integration): a small bias of the predicted v_z otherwise drifts a long stream's height by decimetres.

Faults (counted in ``faults``, logged, never fatal, never a NaN output):
``duplicate`` / ``out_of_order`` (timestamp not after the last one: dropped), ``dropped`` (frames missing
by the timestamp gap: Δt stretched), ``restart`` (seq back to 0, a jump back in time of more than
``restart_after_s``, or a gap above ``restart_after_s``: reset and continue), ``nonfinite_input``,
``nonfinite_output`` (state reset, nothing returned), ``wrong_dof``.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from pathlib import Path

import numpy as np
import torch

from xmorph.causal.model import CausalStudent, StreamStep
from xmorph.interfaces.schema import Frame
from xmorph.motion.dataset import FeatureStats

log = logging.getLogger("xmorph.stream")


def _yaw_xyzw(q: np.ndarray) -> float:
    x, y, z, w = np.asarray(q, np.float64).tolist()
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class CausalRetargeter:
    def __init__(self, student: CausalStudent, src_stats: FeatureStats, tgt_stats: FeatureStats, meta: dict,
                 restart_after_s: float = 1.0, height_leak_s: float = 1.0):
        self.student = student.eval()
        self.net = student.net
        self._step = StreamStep(self.net) if self.net.stateful else self.net.step
        self.meta = meta
        self.fps = float(meta["fps"])
        self.num_source = len(meta["source_joints"])
        self.num_target = len(meta["target_joints"])
        self.height = bool(meta.get("target_height", False))
        self.start_height = float(meta.get("start_height", 0.0))
        self.src_mean, self.src_std = src_stats.mean.double().numpy(), src_stats.std.double().numpy()
        self.tgt_mean, self.tgt_std = tgt_stats.mean.double().numpy(), tgt_stats.std.double().numpy()
        limits = np.asarray(meta.get("limits") or [[-np.inf, np.inf]] * self.num_target, dtype=np.float64)
        self.lo, self.hi = limits[:, 0], limits[:, 1]
        self.restart_after_s = restart_after_s
        self.height_leak = min(1.0, 1.0 / (self.fps * height_leak_s)) if height_leak_s > 0 else 0.0
        self.faults: Counter = Counter()
        self.frames_out = 0
        self.reset()

    @classmethod
    def from_run(cls, run: str | Path, **kwargs) -> "CausalRetargeter":
        from xmorph.causal.trainer import load_student

        student, meta, src, tgt, _ = load_student(run)
        return cls(student, src, tgt, meta, **kwargs)

    def reset(self) -> None:
        self.frames = self.hidden = self.prev = None   # the student's state (source frames, GRU state, outputs)
        self.last = None          # (timestamp, seq, (x, y, z), yaw) of the last accepted frame
        self.pos = None           # robot root position and yaw of the next output
        self.yaw = 0.0

    def _fault(self, kind: str, detail: str) -> None:
        self.faults[kind] += 1
        log.warning("stream fault %s: %s", kind, detail)

    def _features(self, frame: Frame) -> np.ndarray:
        """The normalised causal features c_t of ``frame`` (float32 [C_s]); updates the last-frame memory."""
        (px, py, pz), yaw = np.asarray(frame.root_pos, np.float64).tolist(), _yaw_xyzw(frame.root_rot)
        feat = np.empty(self.num_source + 4)
        feat[:self.num_source] = frame.dof_pos
        if self.last is not None:
            t0, _, (lx, ly, lz), lyaw = self.last
            dt = frame.timestamp - t0
            lost = round(dt * self.fps) - 1
            if lost >= 1:
                self._fault("dropped", f"{lost} frame(s) missing before seq {frame.seq}")
            else:
                dt = 1.0 / self.fps
            dx, dy, dz = (px - lx) / dt, (py - ly) / dt, (pz - lz) / dt
            c, s = math.cos(lyaw), math.sin(lyaw)
            feat[self.num_source:] = (c * dx + s * dy, -s * dx + c * dy, dz, _wrap(yaw - lyaw) / dt)
        else:
            feat[self.num_source:] = 0.0
        self.last = (frame.timestamp, frame.seq, (px, py, pz), yaw)
        return ((feat - self.src_mean) / self.src_std).astype(np.float32)

    def _accept(self, frame: Frame) -> bool:
        if frame.dof_pos.shape != (self.num_source,):
            self._fault("wrong_dof", f"{frame.dof_pos.shape[0]} dof, expected {self.num_source}")
            return False
        if not frame.is_finite():
            self._fault("nonfinite_input", f"seq {frame.seq}")
            return False
        if self.last is None:
            return True
        gap = frame.timestamp - self.last[0]
        restarted = (frame.seq == 0 and self.last[1] != 0) or gap < -self.restart_after_s or gap > self.restart_after_s
        if restarted:
            self._fault("restart", f"seq {self.last[1]} → {frame.seq}, timestamp gap {gap:+.3f} s: state reset")
            self.reset()
            return True
        if gap <= 0:
            self._fault("duplicate" if gap == 0 else "out_of_order", f"seq {frame.seq} at {frame.timestamp:.4f} s "
                        f"after {self.last[0]:.4f} s: dropped")
            return False
        return True

    @torch.inference_mode()
    def step(self, frame: Frame) -> Frame | None:
        """The robot reference for G1 ``frame`` (``None`` if the frame is dropped; see the module docstring)."""
        if not self._accept(frame):
            return None
        first = self.last is None
        x = torch.from_numpy(self._features(frame)).unsqueeze(0)
        if first:
            history, self.hidden, self.prev = self.net.initial_state(x)
            self.frames = torch.cat([history, x.unsqueeze(1)], dim=1)
            self.pos = (float(frame.root_pos[0]), float(frame.root_pos[1]), self.start_height)
            self.yaw = _yaw_xyzw(frame.root_rot)
        else:
            self.frames = torch.cat([self.frames.narrow(1, 1, self.net.context), x.unsqueeze(1)], dim=1)
        y, hidden = self._step(self.frames, self.hidden, self.prev)
        out = y.numpy()[0] * self.tgt_std + self.tgt_mean          # float64
        if not math.isfinite(out.sum()):          # a NaN or an infinity anywhere makes the sum non-finite
            self._fault("nonfinite_output", f"seq {frame.seq}: state reset, nothing published")
            self.reset()
            return None
        self.hidden, self.prev = hidden, torch.cat([self.prev.narrow(1, 1, self.net.prev_outputs - 1), y.unsqueeze(1)], dim=1)
        n = self.num_target
        q = np.minimum(np.maximum(out[:n], self.lo), self.hi)
        vx, vy, vz, w = out[n:n + 4].tolist()
        x0, y0, z0 = self.pos
        yaw = self.yaw
        if self.height:
            z0 = float(out[n + 4])
        ref = Frame("robot_ref", frame.seq, frame.timestamp, np.array([x0, y0, z0]),
                    np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]), q)
        dt = 1.0 / self.fps
        c, s = math.cos(yaw), math.sin(yaw)
        z1 = z0 + vz * dt - self.height_leak * (z0 - self.start_height)
        self.pos = (x0 + (c * vx - s * vy) * dt, y0 + (s * vx + c * vy) * dt, z1)
        self.yaw = _wrap(yaw + w * dt)
        self.frames_out += 1
        return ref


def clip_frames(clip, start_time: float = 0.0, seq0: int = 0) -> list[Frame]:
    """The frames of a :class:`MotionClip` as G1 stream frames (root_rot converted to x, y, z, w)."""
    q = clip.joint_pos.double().numpy()
    p = clip.root_pos.double().numpy()
    r = clip.root_quat.double().numpy()[:, [1, 2, 3, 0]]
    return [Frame("g1_frame", seq0 + i, start_time + i / clip.fps, p[i], r[i], q[i]) for i in range(clip.num_frames)]
