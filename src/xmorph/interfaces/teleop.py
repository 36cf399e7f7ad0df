"""Live sim2sim teleoperation: G1 frame stream → causal retargeter → robot reference stream → student in MuJoCo.

One loop at the robot's control rate (``dt`` = sim_dt × decimation; it sleeps to the wall clock):

1. **receive/decode**: every G1 message queued on the ZMQ subscriber (topic ``g1``), decoded
   (:mod:`xmorph.interfaces.schema`);
2. **causal retargeter**: :class:`~xmorph.interfaces.runtime.CausalRetargeter` on each frame → a robot
   reference frame (source rate, e.g. 30 Hz), re-stepped when ``TeleopConfig.restep`` is set
   (:class:`~xmorph.causal.restep.StreamRestepper`: planted stance feet, as the offline references are) and
   pushed into the :class:`ReferencePlayer`;
3. **reference assembly**: the player samples the reference stream at the control rate, ``delay_s`` behind
   the stream (a jitter buffer), at ``τ, τ + dt, τ + 2dt, τ + 3dt``; a
   :class:`~xmorph.track.reference.ReferenceLibrary` of those 4 frames derives the targets the observation
   terms read (velocities by central differences, gravity, FK points) exactly as in training, and
   :meth:`TrackingEnv.set_reference_window` hands it to the env;
4. **policy**: the deployable student on its observation (current reference frame τ + dt and the
   one-step future τ + 2dt, after the step; ``τ + 3dt`` only feeds their central differences);
5. **physics step**: ``env.step`` (MuJoCo, ``decimation`` substeps, then the observation terms).

Why a delay: the student observes the reference one control step ahead, and the stream is causal, so the
playback runs ``delay_s`` = one source frame period + 3 control steps + 10 ms behind the newest frame
(default; 103 ms for a 30 Hz source at 50 Hz control), enough to interpolate every frame it needs.

Stall / disconnect policy (logged on ``xmorph.teleop``): when the needed frames are not there the last
reference frame received is held (the runtime never publishes a non-finite one, and its joints are clamped
to the robot's ranges); after ``hold_s`` the reference blends over ``blend_s`` to the standing reference (the
robot's default pose at its nominal height, at the held root position and heading). When frames come back
the playback clock is re-anchored to them, their root is moved onto the current reference root (x, y, yaw)
so nothing jumps, and after a stand the reference blends back into the stream over ``blend_s``. A short
pause (frames back before ``hold_s``) re-anchors without a blend.

Measurement: Table 2 metrics (:func:`xmorph.track.evaluate.score`, i.e. :mod:`xmorph.metrics.tracking`) over
the *active segments* — the control steps that follow the live stream (no hold, stand or blend), split at
falls — each without its first ``skip_start_s`` (startup buffer) and last ``skip_end_s`` (shutdown buffer).
A fall is any of the recipe's termination terms except ``ignore_terminations`` (default ``root_drift``:
the reference root is integrated from predicted velocities and drifts from the robot's by design; the
student does not observe it); after a fall the robot is placed back on the current reference.
The latency table uses the same steps. The reference plays on the wall clock and the robot moves ``dt`` per
control step, so a loop slower than the control rate (a loaded host) lets the reference run ahead of the robot:
``realtime_factor`` (simulated seconds per wall second) says how far, with a warning below ``REAL_TIME``.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from bisect import bisect_right
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import torch

from xmorph.errors import XMorphError
from xmorph.interfaces.runtime import CausalRetargeter, clip_frames
from xmorph.interfaces.schema import Frame, MessageError, decode
from xmorph.interfaces.zmq_io import SOURCE_TOPIC, Publisher, Subscriber, replay
from xmorph.motion.clip import MotionClip

if TYPE_CHECKING:
    from xmorph.correct.restep import RestepConfig

log = logging.getLogger("xmorph.teleop")
REAL_TIME = 0.95     # a loop slower than this share of the control rate is reported (simulated s per wall s)
STAGES = ("receive_decode", "causal_retargeter", "restep", "reference_assembly", "policy", "physics_step", "total")
STAGE_NAMES = {"receive_decode": "Receive/decode (ZMQ)", "causal_retargeter": "Causal retargeting student",
               "restep": "Causal re-stepping", "reference_assembly": "Reference assembly", "policy": "Student policy",
               "physics_step": "Physics step (MuJoCo + observations)", "total": "Total (control step)"}
WINDOW = 4             # reference frames per control step: τ, τ + dt (after the step), τ + 2dt (future), τ + 3dt


@dataclass
class TeleopConfig:
    """Settings of a live run (seconds)."""

    delay_s: float | None = None          # playback delay behind the stream (None: 1/source fps + 3 dt + 10 ms)
    hold_s: float = 0.5                   # hold the last reference this long once the stream runs dry
    blend_s: float = 1.0                  # then blend to the standing reference (and back on resume) over this
    stop_after_s: float = 10.0            # end after this long without a frame (a replay: hold + blend + 1 s after it ends)
    first_frame_s: float = 10.0           # give up if no frame arrives within this long
    duration_s: float | None = None       # end after this long (wall clock, from the first frame)
    skip_start_s: float = 2.0             # startup buffer of every active segment
    skip_end_s: float = 1.0               # shutdown buffer of every active segment
    ignore_terminations: tuple[str, ...] = ("root_drift",)
    restep: RestepConfig | None = None    # re-step the streamed references (None: as the causal retargeter gives them)

    def stop_after(self, replay_done: bool) -> float:
        """Seconds without a frame that end the run."""
        return min(self.stop_after_s, self.hold_s + self.blend_s + 1.0) if replay_done else self.stop_after_s


# ----------------------------------------------------------------------------------------- sources
@dataclass
class Stall:
    """Replay pause: stop publishing at ``at_s`` of the clip for ``for_s`` seconds (``inf``: disconnect)."""

    at_s: float
    for_s: float


def parse_stalls(items: list[str] | None) -> list[Stall]:
    """``AT:FOR`` strings (seconds; ``FOR`` = ``stop`` or ``inf`` disconnects for good)."""
    out = []
    for item in items or []:
        at, sep, length = item.partition(":")
        try:
            out.append(Stall(float(at), math.inf if length in ("stop", "inf") else float(length)))
            if not sep or out[-1].at_s < 0 or out[-1].for_s <= 0:
                raise ValueError
        except ValueError:
            raise XMorphError(f"--stall {item!r}: expected AT:FOR in seconds (e.g. 20:3, or 40:stop)") from None
    return sorted(out, key=lambda s: s.at_s)


class Source:
    """A G1 frame subscriber; for ``replay:CLIP`` also the publisher thread that replays the clip over ZMQ."""

    def __init__(self, spec: str, stalls: list[Stall] | None = None, encoding: str = "binary"):
        self.spec, self.thread, self.publisher, self.stalls = spec, None, None, list(stalls or [])
        self.stop = threading.Event()
        if spec.startswith("zmq://"):
            if self.stalls:
                raise XMorphError("--stall is for replay:CLIP sources (a live zmq source stalls by itself)")
            self.endpoint = "tcp://" + spec[len("zmq://"):]
            self.clip = None
        elif spec.startswith("replay:"):
            path = Path(spec[len("replay:"):])
            if not path.is_file():
                raise XMorphError(f"--source {spec}: no clip {path}")
            self.clip = MotionClip.load(path)
            self.publisher = Publisher("tcp://127.0.0.1:*", SOURCE_TOPIC, encoding)
            self.endpoint = self.publisher.endpoint
        else:
            raise XMorphError(f"--source {spec!r}: give zmq://HOST:PORT (a G1 frame publisher, topic 'g1') or "
                              "replay:CLIP.npz (a recorded G1 clip replayed as a live stream)")
        self.sub = Subscriber(self.endpoint, SOURCE_TOPIC)

    def start(self, rate: float | None = None) -> None:
        """Start the replay thread (no-op for a live source)."""
        if self.clip is None:
            return
        self.thread = threading.Thread(target=self._replay, args=(rate or self.clip.fps,), daemon=True,
                                       name="xmorph-replay")
        self.thread.start()

    def _replay(self, rate: float) -> None:
        """Publish the clip (:func:`xmorph.interfaces.zmq_io.replay`), pausing at the stalls."""
        frames, start = clip_frames(self.clip), 0
        for stall in self.stalls + [Stall(len(frames) / self.clip.fps, 0.0)]:
            stop = min(len(frames), int(round(stall.at_s * self.clip.fps)))
            if stop > start:
                replay(frames[start:stop], self.endpoint, rate, publisher=self.publisher, stop=self.stop)
            start = max(start, stop)
            if start >= len(frames) or math.isinf(stall.for_s) or self.stop.wait(stall.for_s):
                return

    def replay_done(self) -> bool:
        """A replay source has published its whole clip (or stopped for good); always False for a live source."""
        return self.thread is not None and not self.thread.is_alive()

    def recv_nowait(self) -> bytes | None:
        return self.sub.recv(0.0)

    def recv(self, timeout_s: float) -> bytes | None:
        return self.sub.recv(timeout_s)

    def close(self) -> None:
        self.stop.set()
        if self.thread is not None:
            self.thread.join(timeout=5.0)
        self.sub.close()
        if self.publisher is not None:
            self.publisher.close()


# ----------------------------------------------------------------------------------------- reference player
def _nlerp(a: np.ndarray, b: np.ndarray, w: float) -> np.ndarray:
    """Normalised linear interpolation of unit quaternions (w, x, y, z), shortest way."""
    if float(a @ b) < 0:
        b = -b
    q = (1 - w) * a + w * b
    return q / np.linalg.norm(q)


def _yaw_wxyz(q: np.ndarray) -> float:
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _rot_z(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


@dataclass
class Pose:
    """One reference frame: joints [n] (rad), root position [3] (m, world), root quaternion [4] (w, x, y, z)."""

    q: np.ndarray
    pos: np.ndarray
    quat: np.ndarray

    def blend(self, other: "Pose", w: float) -> "Pose":
        return Pose((1 - w) * self.q + w * other.q, (1 - w) * self.pos + w * other.pos, _nlerp(self.quat, other.quat, w))


class ReferencePlayer:
    """Jitter buffer, playback clock and stall policy of the robot reference stream (see the module docstring).

    ``push(ref, now)`` adds a retargeted frame that arrived at wall time ``now`` (s); ``window(now)`` returns
    the :data:`WINDOW` poses at ``τ + k·dt`` and whether the step is *active* (following the live stream).

    The playback time τ runs with the wall clock while the stream is live and stops while it is starved
    (``hold``, then ``stand``); a hold ends when the buffer is refilled to ``delay_s`` minus one source frame, so
    a pause whose frames continue where they stopped resumes without a jump. A stream-time jump (back, or
    forward by more than ``restart_gap_s``) or frames after a stand restart the playback: the new root is
    moved onto the current reference root and the joints blend in over ``blend_s``.
    """

    def __init__(self, spec, dt: float, delay_s: float, source_fps: float, hold_s: float, blend_s: float,
                 restart_gap_s: float = 1.0, stall_log_s: float = 0.1):
        self.spec, self.dt, self.delay, self.hold_s, self.blend_s = spec, dt, delay_s, hold_s, blend_s
        self.refill = max((WINDOW - 1) * dt, delay_s - 1.0 / source_fps)   # buffered stream time that ends a hold
        self.restart_gap_s, self.stall_log_s = restart_gap_s, stall_log_s
        self.times: list[float] = []
        self.poses: list[Pose] = []
        self.tau, self.tau_wall = 0.0, 0.0              # playback time τ at wall time tau_wall
        self.move = (0.0, np.zeros(2), np.zeros(2))     # (yaw, from xy, to xy): incoming root → reference root
        self.mode = "wait"                              # wait | live | hold | stand
        self.starved_at = 0.0
        self.stall_logged = False
        self.blend_from: Pose | None = None
        self.blend_at = 0.0
        self.last: Pose | None = None                   # the pose handed out last at τ + dt
        self.events: list[dict] = []
        self.start_wall: float | None = None

    def event(self, now: float, kind: str, message: str, level=logging.WARNING) -> None:
        """Record and log a stream event (``t_s`` from the first frame)."""
        t = now - (self.start_wall if self.start_wall is not None else now)
        self.events.append({"t_s": round(t, 3), "event": kind, "message": message})
        log.log(level, "t=%.2f s %s: %s", t, kind, message)

    # -- input
    def _moved(self, ref: Frame) -> Pose:
        quat = np.asarray(ref.root_rot, np.float64)[[3, 0, 1, 2]]
        yaw, src, dst = self.move
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = ref.root_pos[0] - src[0], ref.root_pos[1] - src[1]
        pos = np.array([dst[0] + c * dx - s * dy, dst[1] + s * dx + c * dy, ref.root_pos[2]])
        return Pose(np.asarray(ref.dof_pos, np.float64), pos, _qmul(_rot_z(yaw), quat))

    def _restart(self, ref: Frame, now: float) -> None:
        """Play from ``ref`` on: its root moved onto the current reference root, the joints blended in."""
        if self.last is not None:
            quat = np.asarray(ref.root_rot, np.float64)[[3, 0, 1, 2]]
            self.move = (_yaw_wxyz(self.last.quat) - _yaw_wxyz(quat), np.asarray(ref.root_pos[:2], np.float64).copy(),
                         self.last.pos[:2].copy())
            self.blend_from, self.blend_at = self.last, now
        self.times, self.poses = [float(ref.timestamp)], [self._moved(ref)]
        self.tau, self.tau_wall = float(ref.timestamp) - self.delay, now
        self.mode = "live"

    def push(self, ref: Frame, now: float) -> None:
        ts = float(ref.timestamp)
        if self.mode == "wait":
            self.start_wall = now
            self._restart(ref, now)
            self.event(now, "start", f"first reference (seq {ref.seq}); playback {1000 * self.delay:.0f} ms behind "
                                     "the stream", logging.INFO)
            return
        gap = ts - self.times[-1]
        if gap <= 0 or gap > self.restart_gap_s:
            self.event(now, "restart", f"stream time jumped {gap:+.2f} s at seq {ref.seq}: playback restarted "
                                       f"(blend {self.blend_s:.2f} s)")
            self._restart(ref, now)
        elif self.mode == "stand":
            self.event(now, "resume", f"source back at seq {ref.seq} after {now - self.starved_at:.2f} s: following "
                                      f"the stream again (blend {self.blend_s:.2f} s)")
            self._restart(ref, now)
        else:
            self.times.append(ts)
            self.poses.append(self._moved(ref))

    # -- output
    def _sample(self, t: float) -> Pose:
        times = self.times
        if t <= times[0]:
            return self.poses[0]
        if t >= times[-1]:
            return self.poses[-1]
        i = bisect_right(times, t)
        a, b = self.poses[i - 1], self.poses[i]
        return a.blend(b, (t - times[i - 1]) / (times[i] - times[i - 1]))

    def standing(self, x: float, y: float, yaw: float) -> Pose:
        """The default standing reference: the robot's default pose at its nominal height, at (x, y, yaw)."""
        spec = self.spec
        return Pose(np.asarray(spec.default_pose, np.float64).copy(), np.array([x, y, spec.nominal_base_height]),
                    _rot_z(yaw))

    def _advance(self, now: float) -> None:
        """Move τ and the mode on to wall time ``now``."""
        if self.mode == "live":
            self.tau += now - self.tau_wall
            if self.tau + (WINDOW - 1) * self.dt > self.times[-1]:          # starved: hold (τ stops)
                self.tau = max(self.times[0], self.times[-1] - (WINDOW - 1) * self.dt)
                self.mode, self.starved_at, self.stall_logged = "hold", now, False
        elif self.mode == "hold" and self.times[-1] - self.tau >= self.refill:     # refilled: play on
            if self.stall_logged:
                self.event(now, "resume", f"frames back after {now - self.starved_at:.2f} s: playback continues")
            self.tau = max(self.tau, self.times[-1] - self.delay)
            self.mode = "live"
        self.tau_wall = now
        if self.mode == "hold" and not self.stall_logged and now - self.starved_at >= self.stall_log_s:
            self.stall_logged = True
            self.event(now, "hold", f"no reference after stream time {self.times[-1]:.2f} s: holding the last "
                                    f"reference (for {self.hold_s:.2f} s, then the standing reference)")
        if self.mode == "hold" and now - self.starved_at >= self.hold_s:
            self.mode = "stand"
            self.event(now, "stand", f"source silent for {self.hold_s:.2f} s: blending to the standing reference "
                                     f"over {self.blend_s:.2f} s")

    def window(self, now: float) -> tuple[list[Pose], bool]:
        """The :data:`WINDOW` poses at τ + k·dt (k = 0 … 3) and whether this step follows the live stream
        (live, or a hold shorter than ``stall_log_s``; not during a stand or a blend)."""
        self._advance(now)
        i = bisect_right(self.times, self.tau) - 2          # forget frames the playback has left behind
        if i > 0:
            del self.times[:i], self.poses[:i]
        poses = [self._sample(self.tau + k * self.dt) for k in range(WINDOW)]
        active = self.mode == "live" or (self.mode == "hold" and not self.stall_logged)
        if self.mode == "stand":
            w = min(1.0, (now - self.starved_at - self.hold_s) / self.blend_s) if self.blend_s > 0 else 1.0
            held = poses[1]
            target = self.standing(held.pos[0], held.pos[1], _yaw_wxyz(held.quat))
            poses = [held.blend(target, w)] * WINDOW
        elif self.blend_from is not None:
            w = min(1.0, (now - self.blend_at) / self.blend_s) if self.blend_s > 0 else 1.0
            poses = [self.blend_from.blend(p, w) for p in poses]
            active = False
            if w >= 1.0:
                self.blend_from = None
        self.last = poses[1]
        return poses, active


# ----------------------------------------------------------------------------------------- the tracker world
class SimTracker:
    """The student acting in one MuJoCo world: its TrackingEnv (N = 1, λ = 0, no noise, no randomisation) with
    the :class:`~xmorph.track.student.StudentObservation` transform, following reference windows."""

    def __init__(self, policy, poses: list[Pose], ignore_terminations=("root_drift",)):
        from xmorph.spec import load_robot
        from xmorph.track.evaluate import EvalProtocol, _FixedStarts, eval_config

        self.policy, self.spec = policy, load_robot(policy.cfg.robot)
        self.dt = self.spec.sim_dt * self.spec.decimation
        window = self.clip(poses)
        self.cfg = eval_config(policy.cfg, [window], self.dt, EvalProtocol(ignore_terminations=ignore_terminations))
        self.env = policy.make_env(self.cfg, [window], noise=False)
        self.base = self.env.base_env
        self.base.sampler = _FixedStarts(1)      # resets place the robot on frame 0 of the window: "now"
        self.td = None

    def clip(self, poses: list[Pose]) -> MotionClip:
        return MotionClip.from_arrays(np.stack([p.q for p in poses]), np.stack([p.pos for p in poses]),
                                      np.stack([p.quat for p in poses]), robot=self.spec.name,
                                      joint_names=list(self.spec.joint_names), fps=1.0 / self.dt, name="stream")

    def library(self, poses: list[Pose]):
        from xmorph.track.reference import ReferenceLibrary

        return ReferenceLibrary([self.clip(poses)], self.spec, 1.0 / self.dt)

    def place(self, library) -> None:
        """Put the robot on the window's first frame (start, and after a fall)."""
        self.base.set_reference_window(library, 0)
        self.td = self.env.reset()

    def act(self) -> torch.Tensor:
        return self.policy.act(self.td)

    def step(self, action: torch.Tensor, library) -> list[str]:
        """One control step toward ``library`` (the window); returns the fall terms that fired (empty: none)."""
        from torchrl.envs.utils import step_mdp

        from xmorph.track import terms as T

        self.td["action"] = action
        self.base.set_reference_window(library, 0)
        td = self.env.step(self.td)
        fired = []
        if bool(td["next", "terminated"].any()):
            fired = [t.label for t in self.cfg.terminations if bool(T.TERMINATIONS[t.term](self.base, **t.params).any())]
            if not torch.isfinite(self.base.s.q).all() or not torch.isfinite(self.base.s.root_pos).all():
                fired.append("unstable")
        self.td = step_mdp(td)
        return fired

    def state(self) -> Pose:
        s = self.base.s
        return Pose(s.q[0].double().numpy().copy(), s.root_pos[0].double().numpy().copy(),
                    s.root_quat[0].double().numpy().copy())


# ----------------------------------------------------------------------------------------- the loop
@dataclass
class _Log:
    """What the loop records per control step (and per received frame)."""

    executed: list[Pose] = field(default_factory=list)
    reference: list[Pose] = field(default_factory=list)
    active: list[bool] = field(default_factory=list)
    segment: list[int] = field(default_factory=list)
    tick_ms: dict = field(default_factory=lambda: {k: [] for k in ("reference_assembly", "policy", "physics_step", "total")})
    frame_ms: dict = field(default_factory=lambda: {"receive_decode": [], "causal_retargeter": []})  # + "restep"
    frame_tick: list[int] = field(default_factory=list)


def _percentiles(values: list[float]) -> dict:
    if not values:
        return {"mean_ms": float("nan"), "p50_ms": float("nan"), "p99_ms": float("nan"), "n": 0}
    v = np.asarray(values)
    return {"mean_ms": float(v.mean()), "p50_ms": float(np.percentile(v, 50)), "p99_ms": float(np.percentile(v, 99)),
            "n": int(v.size)}


def teleop(retargeter: CausalRetargeter, policy, source: Source, cfg: TeleopConfig | None = None,
           viewer: bool = False, progress=None) -> dict:
    """Run the live pipeline until the source stops, ``cfg.duration_s`` or Ctrl-C; returns the measurements
    (see the module docstring) with ``clips`` = (executed, reference) MotionClips at the control rate."""
    from xmorph.track.env import _torch_threads

    cfg = cfg or TeleopConfig()
    spec_names = list(policy.layout["joint_names"])
    if list(retargeter.meta["target_joints"]) != spec_names:
        raise XMorphError(f"the causal retargeter outputs joints {retargeter.meta['target_joints']} but the student "
                          f"tracks {policy.cfg.robot} ({spec_names}): train both for the same robot")
    with _torch_threads(1):
        return _run(retargeter, policy, source, cfg, viewer, progress)


def _run(retargeter, policy, source, cfg, viewer, progress) -> dict:
    from xmorph.spec import load_robot

    spec = load_robot(policy.cfg.robot)
    dt = spec.sim_dt * spec.decimation
    delay = cfg.delay_s if cfg.delay_s is not None else 1.0 / retargeter.fps + (WINDOW - 1) * dt + 0.010
    player = ReferencePlayer(spec, dt, delay, retargeter.fps, cfg.hold_s, cfg.blend_s,
                             restart_gap_s=retargeter.restart_after_s)
    tracker = SimTracker(policy, [player.standing(0.0, 0.0, 0.0)] * WINDOW, cfg.ignore_terminations)  # before the stream
    retargeter.reset()
    rec, falls = _Log(), []
    restepper = None
    if cfg.restep is not None:
        from xmorph.causal.restep import StreamRestepper

        restepper = StreamRestepper(spec, retargeter.fps, cfg.restep, restart_after_s=retargeter.restart_after_s)
        rec.frame_ms["restep"] = []
    counts = {"received": 0, "malformed": 0, "dropped": 0, "overruns": 0}
    view = _Viewer(tracker) if viewer else None

    def take(payload: bytes, tick: int, t0: float) -> None:
        """Decode and retarget one message; the reference goes to the player."""
        counts["received"] += 1
        try:
            frame = decode(payload, retargeter.num_source)
        except MessageError as exc:
            counts["malformed"] += 1
            log.warning("stream fault malformed: %s", exc)
            return
        t1 = time.perf_counter()
        ref = retargeter.step(frame)
        t2 = time.perf_counter()
        if ref is not None and restepper is not None:
            ref = restepper.step(ref)
        t3 = time.perf_counter()
        rec.frame_ms["receive_decode"].append(1000 * (t1 - t0))
        rec.frame_ms["causal_retargeter"].append(1000 * (t2 - t1))
        if restepper is not None:
            rec.frame_ms["restep"].append(1000 * (t3 - t2))
        rec.frame_tick.append(tick)
        if ref is None:
            counts["dropped"] += 1
        else:
            player.push(ref, t3)

    source.start()
    try:
        while player.mode == "wait":          # the first decodable, accepted frame starts the run
            payload = source.recv(cfg.first_frame_s)
            if payload is None:
                raise XMorphError(f"--source {source.spec}: no usable G1 frame within {cfg.first_frame_s:.0f} s")
            take(payload, 0, time.perf_counter())
        rec.frame_tick[:] = [-1] * len(rec.frame_tick)       # warm-up rows
        start = last_arrival = next_tick = counts["first_arrival"] = counts["last_arrival"] = time.perf_counter()
        poses, _ = player.window(start)
        tracker.place(tracker.library(poses))
        tick, segment, pending = 0, 0, False
        try:
            while cfg.duration_s is None or time.perf_counter() - start < cfg.duration_s:
                t_start = t0 = time.perf_counter()
                n_before = counts["received"]
                while (payload := source.recv_nowait()) is not None:
                    take(payload, tick, t0)
                    t0 = time.perf_counter()        # the next message's receive starts here
                t_recv = time.perf_counter()
                if counts["received"] > n_before:
                    last_arrival = counts["last_arrival"] = t_recv
                elif t_recv - last_arrival >= cfg.stop_after(source.replay_done()):
                    player.event(t_recv, "stop", f"no frame for {t_recv - last_arrival:.2f} s: ending the run", logging.INFO)
                    break
                poses, active = player.window(t_recv)
                library = tracker.library(poses)
                t_ref = time.perf_counter()
                action = tracker.act()
                t_pol = time.perf_counter()
                fired = tracker.step(action, library)
                rec.executed.append(tracker.state())
                rec.reference.append(poses[1])
                t_phys = time.perf_counter()
                if fired:
                    falls.append({"t_s": round(t_phys - start, 3), "terms": fired, "segment": segment})
                    player.event(t_phys, "fall", f"{', '.join(fired)}: the robot is placed back on the reference")
                    tracker.place(library)
                    active = False
                if active:
                    segment, pending = segment + pending, False
                pending = pending or not active
                rec.active.append(active)
                rec.segment.append(segment if active else -1)
                for k, v in (("reference_assembly", t_ref - t_recv), ("policy", t_pol - t_ref),
                             ("physics_step", t_phys - t_pol), ("total", t_phys - t_start)):
                    rec.tick_ms[k].append(1000 * v)
                if view is not None:
                    view.sync()
                if progress is not None:
                    progress(tick, t_phys - start, player.mode)
                tick += 1
                next_tick += dt
                wait = next_tick - time.perf_counter()
                if wait > 0:
                    time.sleep(wait)
                elif wait < -dt:                    # more than a step behind: count it, do not try to catch up
                    counts["overruns"] += 1
                    next_tick = time.perf_counter()
        except KeyboardInterrupt:               # Ctrl-C ends the run like the source stopping
            player.event(time.perf_counter(), "stop", "interrupted (Ctrl-C): ending the run", logging.INFO)
            n = min(len(rec.executed), len(rec.reference), len(rec.segment), *(len(v) for v in rec.tick_ms.values()))
            for rows in (rec.executed, rec.reference, rec.active, rec.segment, *rec.tick_ms.values()):
                del rows[n:]
            tick = n
        wall = time.perf_counter() - start
    finally:
        source.close()
        if view is not None:
            view.close()
    return _summarise(rec, falls, counts, player, tracker, retargeter, cfg, delay, tick, wall)


def _summarise(rec: _Log, falls, counts, player, tracker, retargeter, cfg, delay, ticks, wall) -> dict:
    from xmorph.track.evaluate import Rollout, score

    if not rec.executed:
        raise XMorphError("the run ended before its first control step")
    spec, dt = tracker.spec, tracker.dt
    fps = 1.0 / dt
    segs = np.asarray(rec.segment)
    rollouts = []
    fell = {f["segment"]: f["terms"] for f in falls}
    for sid in sorted(set(segs.tolist()) - {-1}):
        idx = np.flatnonzero(segs == sid)
        if len(idx) < 3:                          # too short to difference (its frames are in no metric)
            continue
        ref, exe = ([rec.reference[i] for i in idx], [rec.executed[i] for i in idx])
        rollouts.append(Rollout(f"segment {sid}", tracker.clip(ref), tracker.clip(exe), sid in fell, fell.get(sid, []),
                                len(idx) / fps))
    metrics = score(rollouts, spec, cfg.skip_start_s, cfg.skip_end_s) if rollouts else {"clips": [], "pooled": {}}
    # latency rows: the control steps that count for the metrics (active, buffers removed)
    keep = np.zeros(len(segs), dtype=bool)
    b0, b1 = int(round(cfg.skip_start_s * fps)), int(round(cfg.skip_end_s * fps))
    for sid in set(segs.tolist()) - {-1}:
        idx = np.flatnonzero(segs == sid)
        keep[idx[b0:len(idx) - b1]] = True
    rows = "active segments, buffers removed"
    if not keep.any():
        keep[:], rows = True, "every control step (no active segment outlasted its buffers)"
    latency = {}
    ft = np.asarray(rec.frame_tick, dtype=np.int64)
    fkeep = (ft >= 0) & keep[ft.clip(0, max(0, len(keep) - 1))] if len(keep) else np.zeros(len(ft), dtype=bool)
    for k in STAGES:                              # a stage that was not run (restep, when off) has no row
        if k in rec.frame_ms:
            latency[k] = _percentiles(list(np.asarray(rec.frame_ms[k])[fkeep]))
        elif k in rec.tick_ms:
            latency[k] = _percentiles(list(np.asarray(rec.tick_ms[k])[keep]))
    modes = {"active": int(np.sum(rec.active)), "inactive": int(len(rec.active) - np.sum(rec.active))}
    executed, reference = tracker.clip(rec.executed), tracker.clip(rec.reference)
    refs = counts["received"] - counts["malformed"] - counts["dropped"]
    streamed = counts["last_arrival"] - counts["first_arrival"]
    realtime = ticks * dt / wall if wall else None
    if realtime is not None and realtime < REAL_TIME:
        log.warning("the loop ran at %.1f Hz, %.0f %% of real time: the reference, played on the wall clock, ran "
                    "%.2f× faster than the simulated robot, so the tracking metrics also measure this host's speed",
                    ticks / wall, 100 * realtime, 1 / realtime)
    return {
        "robot": spec.name, "control_dt_s": dt, "source_fps": retargeter.fps,
        "delay_ms": 1000 * delay, "buffers_s": {"startup": cfg.skip_start_s, "shutdown": cfg.skip_end_s},
        "hold_s": cfg.hold_s, "blend_s": cfg.blend_s, "ignore_terminations": list(cfg.ignore_terminations),
        "restep": asdict(cfg.restep) if cfg.restep is not None else None,
        "ticks": ticks, "wall_s": wall, "loop_hz": ticks / wall if wall else None, "realtime_factor": realtime,
        "overruns": counts["overruns"],
        "reference_hz": (refs - 1) / streamed if streamed > 0 else None, "streamed_s": streamed,
        "frames_received": counts["received"], "malformed": counts["malformed"], "dropped": counts["dropped"],
        "stream_faults": dict(retargeter.faults), "steps": modes,
        "latency": latency, "latency_rows": rows, "metrics": metrics, "falls": falls, "events": player.events,
        "clips": (executed, reference),
    }


class _Viewer:
    """mujoco.viewer passive window showing world 0 (only with ``--viewer``)."""

    def __init__(self, tracker: SimTracker):
        import mujoco
        import mujoco.viewer

        self.tracker = tracker
        self.data = mujoco.MjData(tracker.base.model)
        self.handle = mujoco.viewer.launch_passive(tracker.base.model, self.data)

    def sync(self) -> None:
        import mujoco

        if not self.handle.is_running():
            return
        self.data.qpos[:] = self.tracker.base._qpos[0]
        mujoco.mj_forward(self.tracker.base.model, self.data)
        self.handle.sync()

    def close(self) -> None:
        self.handle.close()


def write_video(result: dict, out: str | Path, width: int = 480, height: int = 360, progress: bool = True) -> dict:
    """The run's executed motion (solid) with the reference it was given as a ghost (:mod:`xmorph.viz.video`)."""
    from xmorph.viz.video import render_clips

    executed, reference = result["clips"]
    executed.name, reference.name = "executed (MuJoCo)", "reference stream"
    video = render_clips([executed, reference], out, layout="overlay", progress=progress, width=width, height=height)
    return video.as_dict()


def load_student_policy(run: str | Path, torchscript: bool = False):
    """The student of ``run`` as a :class:`~xmorph.track.evaluate.Policy`; with ``torchscript`` its exported
    ``student.pt`` (the deployable file) acts instead of the in-library network."""
    from xmorph.track.evaluate import load_policy

    policy = load_policy(run)
    if policy.kind != "student":
        raise XMorphError(f"--student {run}: a {policy.kind} run — teleop runs the deployable student "
                          "(xmorph train tracker --stage student)")
    if torchscript:
        path = Path(run) / "student.pt"
        if not path.is_file():
            raise XMorphError(f"--torchscript: no {path} — export it with xmorph.track.export.export_student")
        policy.net = torch.jit.load(str(path)).eval()
    return policy
