"""Reference library for tracking: many clips of one robot, at the control rate, with derived targets.

All clips are resampled to the env's control rate and concatenated into flat tensors ``[F, ...]`` (F = total
frames); a world follows one clip from a start frame (``offset[c] + t``). Derived per-frame targets: joint
velocities, base-frame and world root velocities, projected gravity, feet/end-effector positions (world and
heading frame, through the robot's FK) and foot contacts (foot height below a threshold).

:class:`AdaptiveSampler` picks (clip, start frame) per episode: clips are cut into bins of ``bin_s`` seconds;
a failure (termination) counts against the bin where it happened, smoothed by an EMA, and starts are drawn
∝ failure rate (shifted one bin earlier) mixed with ``uniform_ratio`` uniform — mjlab's adaptive sampling.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from xmorph.motion.clip import MotionClip
from xmorph.motion.resample import resample
from xmorph.track import quat

KEYS = ("joint_pos", "joint_vel", "root_pos", "root_quat", "lin_vel_w", "ang_vel_w", "lin_vel_b", "ang_vel_b",
        "gravity_b", "points_w", "points_h", "contact", "root_rot2")


class ReferenceLibrary:
    """Clips of one robot at ``fps`` (the control rate) as flat tensors; see the module docstring."""

    def __init__(self, clips: list[MotionClip], spec, fps: float, contact_height: float = 0.04):
        from xmorph.motion.fk import clip_points

        if not clips:
            raise ValueError("a reference library needs at least one clip")
        self.spec, self.fps, self.names = spec, float(fps), [c.name or f"clip{i}" for i, c in enumerate(clips)]
        parts: dict[str, list[torch.Tensor]] = {k: [] for k in KEYS}
        lengths = []
        for clip in clips:
            clip = clip if abs(clip.fps - fps) < 1e-6 else resample(clip, fps)
            clip = clip.to(torch.float64)
            q, p, r = clip.joint_pos, clip.root_pos, clip.root_quat
            lengths.append(clip.num_frames)
            qd = _diff(q, fps)
            v_w = _diff(p, fps)
            dq = quat.mul(r[1:], quat.conj(r[:-1]))
            w_w = quat.to_axis_angle(dq) * fps
            w_w = torch.cat([w_w, w_w[-1:]], 0)
            pts = clip_points(clip, spec).to(torch.float64)                     # [T, P, 3]
            rel = pts - p.unsqueeze(1)
            yq = quat.yaw_quat(r).unsqueeze(1).expand(-1, pts.shape[1], -1)
            parts["joint_pos"].append(q)
            parts["joint_vel"].append(qd)
            parts["root_pos"].append(p)
            parts["root_quat"].append(r)
            parts["lin_vel_w"].append(v_w)
            parts["ang_vel_w"].append(w_w)
            parts["lin_vel_b"].append(quat.rotate_inv(r, v_w))
            parts["ang_vel_b"].append(quat.rotate_inv(r, w_w))
            parts["gravity_b"].append(quat.rotate_inv(r, torch.tensor([0.0, 0.0, -1.0], dtype=r.dtype).expand_as(p)))
            parts["points_w"].append(pts)
            parts["points_h"].append(quat.rotate_inv(yq, rel))
            parts["contact"].append(pts[:, : len(spec.feet), 2] < contact_height)
            parts["root_rot2"].append(quat.matrix(r)[..., :2])                  # first two columns of R [T, 3, 2]
        self.data = {k: torch.cat(v, 0).float() if k != "contact" else torch.cat(v, 0) for k, v in parts.items()}
        # one packed float32 row per frame: a world's whole reference frame is one row gather (``rows``)
        self.layout: dict[str, tuple[int, int, tuple[int, ...]]] = {}
        cols, at = [], 0
        for k in KEYS:
            x = self.data[k]
            width = int(np.prod(x.shape[1:])) if x.dim() > 1 else 1
            self.layout[k] = (at, at + width, tuple(x.shape[1:]))
            cols.append(x.float().reshape(x.shape[0], width))
            at += width
        self.table = torch.cat(cols, 1).contiguous()
        self.lengths = torch.tensor(lengths)
        self.offsets = torch.cat([torch.zeros(1, dtype=torch.long), self.lengths.cumsum(0)[:-1]])
        self.clip_of_frame = torch.repeat_interleave(torch.arange(len(clips)), self.lengths)
        self.descriptor = self._descriptors()

    DESCRIPTOR = ("mean_vx", "mean_vy", "mean_yaw_rate", "std_vx", "std_vy", "std_yaw_rate", "mean_height_error",
                  "stance_fraction")

    def _descriptors(self) -> torch.Tensor:
        """Per-clip motion descriptor [C, 8] (:attr:`DESCRIPTOR`): mean and std of the base-frame velocity (vx, vy
        m/s, yaw rate rad/s), the mean root height minus the spec's nominal height (m) and the fraction of
        foot-frames in contact — defined the same way for any clip, seen in training or not."""
        d = self.data
        vel = torch.cat([d["lin_vel_b"][:, :2], d["ang_vel_b"][:, 2:]], 1)
        height = d["root_pos"][:, 2:] - float(self.spec.nominal_base_height)
        stance = d["contact"].float().mean(1, keepdim=True)
        rows = []
        for a, n in zip(self.offsets.tolist(), self.lengths.tolist()):
            v = vel[a:a + n]
            rows.append(torch.cat([v.mean(0), v.std(0, unbiased=False), height[a:a + n].mean(0), stance[a:a + n].mean(0)]))
        return torch.stack(rows).float()

    @property
    def num_clips(self) -> int:
        return len(self.names)

    @property
    def num_frames(self) -> int:
        return int(self.lengths.sum())

    def field(self, rows: torch.Tensor, key: str) -> torch.Tensor:
        """``key`` of packed ``rows`` [..., D] (gathered from :attr:`table`) as [..., *shape] (a view)."""
        a, b, shape = self.layout[key]
        x = rows[..., a:b]
        x = x.view(x.shape[:-1] + shape) if shape != (b - a,) else x
        return x > 0.5 if key == "contact" else x

    def index(self, clip: torch.Tensor, t: torch.Tensor, offset: int = 0) -> torch.Tensor:
        """Flat frame index of ``t + offset`` in ``clip`` (per world), clamped to the clip."""
        tt = (t + offset).clamp(min=0)
        tt = torch.minimum(tt, self.lengths[clip] - 1)
        return self.offsets[clip] + tt


def _diff(x: torch.Tensor, fps: float) -> torch.Tensor:
    """Central differences (one-sided at the ends), per second."""
    d = torch.empty_like(x)
    d[1:-1] = (x[2:] - x[:-2]) * (fps / 2)
    d[0] = (x[1] - x[0]) * fps
    d[-1] = (x[-1] - x[-2]) * fps
    return d


class AdaptiveSampler:
    """Start-frame sampling by failure rate per bin (mjlab-style); state saved in checkpoints."""

    def __init__(self, library: ReferenceLibrary, bin_s: float = 1.0, uniform_ratio: float = 0.1, alpha: float = 0.01,
                 min_frames: int = 10):
        self.lib, self.uniform_ratio, self.alpha = library, float(uniform_ratio), float(alpha)
        bin_frames = max(1, int(round(bin_s * library.fps)))
        self.bin_frames = bin_frames
        usable = (library.lengths - min_frames).clamp(min=1)                 # starts leave ≥ min_frames to run
        self.bins_per_clip = ((usable + bin_frames - 1) // bin_frames).clamp(min=1)
        self.bin_offset = torch.cat([torch.zeros(1, dtype=torch.long), self.bins_per_clip.cumsum(0)[:-1]])
        self.num_bins = int(self.bins_per_clip.sum())
        self.bin_clip = torch.repeat_interleave(torch.arange(library.num_clips), self.bins_per_clip)
        self.bin_start = torch.arange(self.num_bins) - self.bin_offset[self.bin_clip]
        self.usable = usable
        self.failure = torch.zeros(self.num_bins)

    def bin_of(self, clip: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        b = (t // self.bin_frames).clamp(max=self.bins_per_clip[clip] - 1)
        return self.bin_offset[clip] + b

    def probabilities(self) -> torch.Tensor:
        f = self.failure.clone()
        # a failure in bin b makes starts in b and in the bin before it likelier (start a little earlier)
        shifted = torch.zeros_like(f)
        shifted[:-1] = f[1:]
        same_clip = torch.zeros_like(f, dtype=torch.bool)
        same_clip[:-1] = self.bin_clip[:-1] == self.bin_clip[1:]
        f = f + 0.5 * shifted * same_clip
        uniform = torch.full_like(f, 1.0 / self.num_bins)
        if f.sum() <= 0:
            return uniform
        return (1 - self.uniform_ratio) * f / f.sum() + self.uniform_ratio * uniform

    def update(self, clip: torch.Tensor, t: torch.Tensor, failed: torch.Tensor, ended: torch.Tensor) -> None:
        """Record episodes that ``ended`` at frame ``t`` of ``clip``; ``failed`` marks terminations."""
        if not bool(ended.any()):
            return
        b = self.bin_of(clip[ended], t[ended])
        counts = torch.zeros(self.num_bins).index_add_(0, b, failed[ended].float())
        visits = torch.zeros(self.num_bins).index_add_(0, b, torch.ones(len(b)))
        rate = torch.where(visits > 0, counts / visits.clamp(min=1), self.failure)
        self.failure = (1 - self.alpha) * self.failure + self.alpha * rate

    def sample(self, n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        bins = torch.multinomial(self.probabilities(), n, replacement=True, generator=generator)
        clip = self.bin_clip[bins]
        start = self.bin_start[bins] * self.bin_frames
        width = torch.minimum(torch.full_like(start, self.bin_frames), self.usable[clip] - start).clamp(min=1)
        t = start + (torch.rand(n, generator=generator) * width).long()
        return clip, t

    def state_dict(self) -> dict:
        return {"failure": self.failure.clone()}

    def load_state_dict(self, state: dict) -> None:
        if state["failure"].shape == self.failure.shape:
            self.failure = state["failure"].clone()


# ----------------------------------------------------------------------------------------- test references
GAITS = {"walk": (0.4, 0.0, 1.6), "trot": (0.7, 0.0, 2.2), "turn": (0.25, 0.5, 1.6), "stand": (0.0, 0.0, 0.0)}


def synthetic_clip(spec, kind: str = "walk", seconds: float = 12.0, fps: float = 50.0, speed_scale: float = 1.0,
                   amplitude: float = 0.25, seed: int = 0, name: str | None = None) -> MotionClip:
    """A simple kinematic reference: default pose, root gliding at constant speed/yaw rate at the nominal
    height, each leg swinging sinusoidally (legs alternate phase; trot-like). Not physically consistent — for
    tests and smoke runs; real training uses corrected references or ``xmorph.motion.synth``."""
    if kind not in GAITS:
        raise ValueError(f"unknown synthetic gait {kind!r}; valid: {', '.join(GAITS)}")
    vx, wz, freq = GAITS[kind]
    vx *= speed_scale
    rng = np.random.default_rng(seed)
    frames = int(round(seconds * fps)) + 1
    t = np.arange(frames) / fps
    phase0 = rng.uniform(0, 2 * np.pi)
    q = np.tile(spec.default_pose, (frames, 1)).astype(np.float64)
    parts = list(spec.parts.values()) or [spec.joint_names]
    for i, joints in enumerate(parts):
        leg_phase = phase0 + np.pi * ((i + (i // 2)) % 2)
        for k, j in enumerate(spec.joint_index([n for n in joints if n in spec.joint_names])):
            if k == 0:
                continue                            # the abduction/base joint stays put
            lo, hi = spec.joint_limits[j]
            amp = amplitude * (0.6 if k == 1 else 1.0) * (1 if freq > 0 else 0)
            q[:, j] = np.clip(q[:, j] + amp * np.sin(2 * np.pi * freq * t + leg_phase + 0.5 * k), lo, hi)
    psi = wz * t
    dx = vx * np.cos(psi) / fps
    dy = vx * np.sin(psi) / fps
    root = np.zeros((frames, 3))
    root[1:, 0] = np.cumsum(dx[:-1])
    root[1:, 1] = np.cumsum(dy[:-1])
    root[:, 2] = spec.nominal_base_height
    quat_ = np.stack([np.cos(psi / 2), 0 * psi, 0 * psi, np.sin(psi / 2)], axis=1)
    return MotionClip.from_arrays(q, root, quat_, robot=spec.name, joint_names=spec.joint_names, fps=fps,
                                  name=name or f"{kind}_{seed}", meta={"source": "synthetic"})


def load_references(cfg, spec, fps: float) -> tuple[list[MotionClip], list[MotionClip]]:
    """(train, held-out) clips from a :class:`~xmorph.track.config.ReferenceCfg`."""
    from pathlib import Path

    clips: list[MotionClip] = []
    if cfg.source == "synthetic":
        for kind in cfg.kinds:
            for i in range(cfg.clips_per_kind):
                clips.append(synthetic_clip(spec, kind, cfg.clip_s, fps, speed_scale=0.8 + 0.2 * i, seed=cfg.seed + i,
                                            name=f"{kind}_{i}"))
    elif cfg.source == "synth":
        clips = synth_references(spec, cfg)
        return _split_by_behaviour(clips, cfg.held_out, cfg.seed)
    else:
        folder = Path(cfg.source)
        files = sorted(folder.glob("*.npz"))
        if not files:
            raise FileNotFoundError(f"references.source {folder}: no .npz clips there")
        clips = [MotionClip.load(f) for f in files]
        for c in clips:
            c.check_robot(spec)
    n_held = int(math.floor(len(clips) * cfg.held_out))
    rng = np.random.default_rng(cfg.seed)
    order = rng.permutation(len(clips))
    held = [clips[i] for i in sorted(order[:n_held])]
    train = [clips[i] for i in sorted(order[n_held:])]
    return train or clips, held


# ----------------------------------------------------------------------------------------- synthesized references
LOCOMOTION = ("trot", "walk", "tripod", "turn_in_place", "side_step", "start_stop", "stand")


_SYNTH_CACHE: dict = {}


def synth_references(spec, cfg) -> list[MotionClip]:
    """:func:`synthesize_references`, memoised in-process (envs for training, evaluation and students share it)."""
    key = (spec.name, str(getattr(spec, "file", "")), tuple(cfg.behaviours), float(cfg.minutes), float(cfg.clip_s),
           tuple(float(v) for v in cfg.speed), int(cfg.seed))
    if key not in _SYNTH_CACHE:
        _SYNTH_CACHE[key] = synthesize_references(spec, cfg)
    return list(_SYNTH_CACHE[key])


def synthesize_references(spec, cfg) -> list[MotionClip]:
    """Clips of ``cfg.behaviours`` from :mod:`xmorph.motion.synth` (kinematically clean: feet in stance do not
    slip), ``cfg.minutes`` in all, ``cfg.clip_s`` seconds each, behaviours round-robin with randomised commands
    (gait speed ∈ ``cfg.speed`` × the gait's limit, some with a yaw rate or a lateral component; turn and side-step
    directions both ways). Deterministic by ``cfg.seed``; labels in ``clip.meta['label']``."""
    from xmorph.errors import XMorphError
    from xmorph.motion.synth import BEHAVIOURS, available_behaviours, synthesize
    from xmorph.motion.synth.behaviours import default_gait
    from xmorph.motion.synth.morphology import analyse
    from xmorph.motion.synth.plan import max_speed

    avail = available_behaviours(spec)
    names = list(cfg.behaviours) or [b for b in LOCOMOTION if avail.get(b, "unknown") is None]
    can = [n for n, r in avail.items() if r is None]
    for b in names:
        if b not in avail:
            raise XMorphError(f"references.behaviours: unknown behaviour {b!r} — {spec.name} can do: {', '.join(can)}")
        if avail[b] is not None:
            raise XMorphError(f"references.behaviours: {spec.name} cannot do {b!r} ({avail[b]}) — it can do: {', '.join(can)}")
    if not names:
        raise XMorphError(f"references.source synth: {spec.name} has no locomotion behaviour; it can do: {', '.join(can)}")
    clip_s = float(min(600.0, max(1.5, cfg.clip_s)))
    n_clips = max(len(names), int(math.ceil(cfg.minutes * 60.0 / clip_s)))
    morph = analyse(spec)
    rng = np.random.default_rng(cfg.seed)
    lo, hi = (float(cfg.speed[0]), float(cfg.speed[1])) if len(cfg.speed) == 2 else (0.2, 0.7)
    base_gait = default_gait(morph)
    clips = []
    for i in range(n_clips):
        name = names[i % len(names)]
        b = BEHAVIOURS[name]
        p: dict = {}
        if "gait" in b.tags and "speed" in b.params:
            p["speed"] = float(rng.uniform(lo, hi) * max_speed(morph, name, 0))
            u = rng.random()
            if u < 0.3 and "yaw_rate" in b.params:
                p["yaw_rate"] = float(rng.uniform(0.1, 0.5) * min(1.2, max_speed(morph, name, 2)) * rng.choice([-1, 1]))
            elif u < 0.45 and "lateral" in b.params:
                p["lateral"] = float(rng.uniform(0.1, 0.3) * max_speed(morph, name, 1) * rng.choice([-1, 1]))
        elif name == "turn_in_place":
            p["yaw_rate"] = float(rng.uniform(0.3, 0.8) * min(1.2, max_speed(morph, base_gait, 2)) * rng.choice([-1, 1]))
        elif name == "side_step":
            p["speed"] = float(rng.uniform(lo, hi) * max_speed(morph, base_gait, 1) * rng.choice([-1, 1]))
        elif name == "start_stop":
            p["speed"] = float(rng.uniform(lo, hi) * max_speed(morph, base_gait, 0))
        res = synthesize(spec, name, seconds=clip_s, params=p, seed=int(rng.integers(2**31)), clip_name=f"{name}_{i}")
        clip = res.clip
        clip.meta.setdefault("behaviour", name)
        clips.append(clip)
    return clips


def _split_by_behaviour(clips: list[MotionClip], held_out: float, seed: int) -> tuple[list[MotionClip], list[MotionClip]]:
    """(train, held-out), held out per behaviour (each behaviour with ≥ 2 clips keeps one for training and, with
    ``held_out`` > 0, gives at least one to the held-out set)."""
    groups: dict[str, list[int]] = {}
    for i, c in enumerate(clips):
        groups.setdefault(str(c.meta.get("behaviour", "")), []).append(i)
    rng = np.random.default_rng(seed)
    held_ids: set[int] = set()
    for ids in groups.values():
        k = int(math.floor(len(ids) * held_out))
        if held_out > 0 and len(ids) >= 2:
            k = min(max(k, 1), len(ids) - 1)
        held_ids.update(int(j) for j in rng.permutation(ids)[:k])
    train = [c for i, c in enumerate(clips) if i not in held_ids]
    held = [c for i, c in enumerate(clips) if i in held_ids]
    return train or clips, held
