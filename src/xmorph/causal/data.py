"""Paired training data of the causal student: (G1 clip, corrected robot clip) with the same name and length.

A pairs directory holds ``source/NAME.npz`` (G1) and ``target/NAME.npz`` (the offline stack's corrected
reference), xmorph clips (:meth:`MotionClip.save`). ``g1/`` and ``<target robot>/`` are accepted in place
of ``source/`` and ``target/``.

Source features are *causal*: the offline features use forward differences (frame t's root velocity
needs frame t+1), so the student sees c_t = [q_t | v_{t−1} | ω_{t−1}] — the root motion from frame t−1
to t, which a live stream has at frame t — and zero root motion at the first frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.features import FeatureLayout, clip_to_features


@dataclass
class Pair:
    name: str
    source: MotionClip
    target: MotionClip


def causal_source_features(clip: MotionClip) -> torch.Tensor:
    """[T, n + 4] causal features of a source clip (see the module docstring)."""
    n = len(clip.joint_names)
    f = clip_to_features(clip, FeatureLayout(n)).double()
    out = f.clone()
    out[1:, n:] = f[:-1, n:]
    out[0, n:] = 0.0
    return out


def target_features(clip: MotionClip, height: bool = False) -> torch.Tensor:
    return clip_to_features(clip, FeatureLayout(len(clip.joint_names), height=height)).double()


def _side_dirs(root: Path) -> tuple[Path, Path]:
    if (root / "source").is_dir() and (root / "target").is_dir():
        return root / "source", root / "target"
    subdirs = [d for d in root.iterdir() if d.is_dir()] if root.is_dir() else []
    g1 = [d for d in subdirs if d.name == "g1"]
    others = [d for d in subdirs if d.name != "g1" and not d.name.startswith(".")]
    if g1 and len(others) == 1:
        return g1[0], others[0]
    raise XMorphError(f"{root}: not a pairs directory — expected source/ and target/ (or g1/ and one robot folder) "
                      "holding xmorph .npz clips with the same names")


def load_pairs(root: str | Path) -> list[Pair]:
    """All pairs of ``root`` (sorted by name). Raises :class:`XMorphError` on unmatched or mismatched clips."""
    root = Path(root)
    src_dir, tgt_dir = _side_dirs(root)
    src = {p.stem: p for p in sorted(src_dir.glob("*.npz"))}
    tgt = {p.stem: p for p in sorted(tgt_dir.glob("*.npz"))}
    names = sorted(set(src) & set(tgt))
    if not names:
        raise XMorphError(f"{root}: no clip name appears in both {src_dir.name}/ and {tgt_dir.name}/")
    pairs = []
    for name in names:
        s, t = MotionClip.load(src[name]), MotionClip.load(tgt[name])
        if s.num_frames != t.num_frames or abs(s.fps - t.fps) > 1e-6:
            raise XMorphError(f"{root}: pair {name!r} has {s.num_frames} source frames at {s.fps:g} fps but "
                              f"{t.num_frames} target frames at {t.fps:g} fps — pairs must be frame-aligned")
        pairs.append(Pair(name, s, t))
    robots = {(p.source.robot, p.target.robot, tuple(p.target.joint_names)) for p in pairs}
    if len(robots) > 1:
        raise XMorphError(f"{root}: pairs mix robots {sorted({r[:2] for r in robots})} — one task per directory")
    return pairs


def save_pairs(root: str | Path, pairs: list[Pair]) -> Path:
    root = Path(root)
    for p in pairs:
        p.source.save(root / "source" / f"{p.name}.npz")
        p.target.save(root / "target" / f"{p.name}.npz")
    return root


def resolve_pairs(pairs: str | None = None, offline: str | None = None, corrector: str | None = None) -> Path:
    """The pairs directory: ``--pairs DIR``, else ``RUN2/pairs`` (the corrector run's export), else RUN2 itself."""
    if pairs:
        return Path(pairs)
    for run in (corrector, offline):
        if not run:
            continue
        for cand in (Path(run) / "pairs", Path(run)):
            try:
                _side_dirs(cand)
                return cand
            except XMorphError:
                continue
    raise XMorphError(f"no paired clips found under --corrector {corrector!r} / --offline {offline!r} — export the "
                      "corrected references as RUN2/pairs/{source,target}/NAME.npz, or pass --pairs DIR")


def _yaw_quat(yaw: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(yaw / 2), np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2)], -1)


def synthetic_pairs(num_clips: int = 4, frames: int = 120, fps: float = 30.0, source_joints: int = 6,
                    target_joints: int = 4, delay: int = 2, seed: int = 0) -> tuple[list[Pair], np.ndarray]:
    """Toy pairs whose target is a fixed linear map of the source, ``delay`` frames late (a causal mapping).

    Returns (pairs, target joint limits [n_t, 2]). Source joints are random sums of sines; the root walks
    forward while turning slowly; the target root follows the source root, delayed, at 0.5× the height.
    """
    rng = np.random.default_rng(seed)
    w = rng.normal(0, 0.5, (target_joints, source_joints))
    b = rng.normal(0, 0.1, target_joints)
    pairs = []
    t = np.arange(frames + delay) / fps
    for i in range(num_clips):
        freq = rng.uniform(0.3, 1.5, (source_joints, 1))
        phase = rng.uniform(0, 2 * math.pi, (source_joints, 1))
        q = (0.4 * np.sin(2 * math.pi * freq * t + phase)).T                    # [T + d, n_s]
        speed, turn = rng.uniform(0.2, 1.0), rng.uniform(-0.5, 0.5)
        yaw = turn * t + 0.2 * np.sin(t)
        pos = np.zeros((len(t), 3))
        pos[1:, 0] = np.cumsum(np.cos(yaw[:-1]) * speed / fps)
        pos[1:, 1] = np.cumsum(np.sin(yaw[:-1]) * speed / fps)
        pos[:, 2] = 0.75 + 0.02 * np.sin(3 * t)
        sl, tl = slice(delay, None), slice(0, frames)
        src = MotionClip.from_arrays(q[sl], pos[sl], _yaw_quat(yaw[sl]), robot="toy_src",
                                     joint_names=[f"s{j}" for j in range(source_joints)], fps=fps, name=f"clip{i}")
        tpos = pos[tl].copy()
        tpos[:, 2] *= 0.5
        tgt = MotionClip.from_arrays(q[tl] @ w.T + b, tpos, _yaw_quat(yaw[tl]), robot="toy_dst",
                                     joint_names=[f"d{j}" for j in range(target_joints)], fps=fps, name=f"clip{i}")
        pairs.append(Pair(f"clip{i}", src, tgt))
    limits = np.stack([np.full(target_joints, -2.0), np.full(target_joints, 2.0)], -1)
    return pairs, limits
