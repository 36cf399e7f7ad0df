"""Checks and helpers shared by the format modules: every error names the file, the field and the fix."""

from __future__ import annotations

import os
import secrets
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from xmorph.motion.clip import QUAT_TOLERANCE, MotionError

MIN_FPS, MAX_FPS = 1.0, 1000.0
G1_WRISTS = [f"{side}_wrist_{axis}_joint" for side in ("left", "right") for axis in ("roll", "pitch", "yaw")]


@dataclass
class ImportOptions:
    """What the user told the importer (all optional).

    Attributes:
        robot: robot spec name or YAML path (formats without the robot in the file default to ``g1``).
        fps: frame rate (frames/s); overrides the file's when given.
        renormalise: normalise non-unit root quaternions (recorded in ``meta['repairs']``) instead of failing.
        clip_limits: clamp joint angles into the robot's limits (recorded in ``meta['repairs']``).
        clip: in a file holding several clips, import only this one.
    """

    robot: str | None = None
    fps: float | None = None
    renormalise: bool = False
    clip_limits: bool = False
    clip: str | None = None


def check_nonempty(path: Path) -> None:
    if not path.is_file():
        raise MotionError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise MotionError(f"{path}: the file is empty (0 bytes) — re-export or re-download it")


def field(data: Any, key: str, path: Path, what: str, fmt: str) -> Any:
    """``data[key]``, or an error naming the missing field and what the ``fmt`` format holds."""
    try:
        return data[key]
    except (KeyError, IndexError, TypeError, ValueError):
        pass
    keys = sorted(map(str, data.keys())) if hasattr(data, "keys") else []
    raise MotionError(f"{path}: field {key!r} ({what}) is missing (found {keys}) — "
                      f"is this really a {fmt} file? pass --format to choose another importer")


def array(path: Path, name: str, value: Any, cols: int | None = None, ndim: int = 2) -> np.ndarray:
    """``value`` as a finite float64 array [T, cols] (or of ``ndim`` dims); errors name ``path`` and ``name``."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise MotionError(f"{path}: field {name!r} is not numeric (got {type(value).__name__}) — "
                          "the file is corrupt or not this format") from None
    if a.ndim != ndim:
        raise MotionError(f"{path}: field {name!r} has shape {a.shape}, expected {ndim} dimensions "
                          f"(frames first) — the file is corrupt or not this format")
    if cols is not None and a.shape[-1] != cols:
        raise MotionError(f"{path}: field {name!r} has {a.shape[-1]} columns (shape {a.shape}), expected {cols}")
    if a.shape[0] == 0:
        raise MotionError(f"{path}: field {name!r} has 0 frames — the clip is empty")
    bad = ~np.isfinite(a)
    if bad.any():
        frame = int(np.nonzero(bad.reshape(len(a), -1).any(-1))[0][0])
        raise MotionError(f"{path}: field {name!r} has {int(bad.sum())} NaN/Inf values (first at frame {frame}) — "
                          "fix the source or cut the clip before that frame")
    return a


def same_frames(path: Path, arrays: dict[str, np.ndarray]) -> int:
    counts = {k: len(v) for k, v in arrays.items()}
    if len(set(counts.values())) != 1:
        raise MotionError(f"{path}: fields have different frame counts {counts} — the file is truncated or corrupt")
    return next(iter(counts.values()))


def quaternion(path: Path, name: str, q: np.ndarray, renormalise: bool) -> None:
    """Reject non-unit quaternions unless ``renormalise`` (MotionClip.from_arrays then repairs and records it)."""
    norm = np.linalg.norm(q, axis=-1)
    off = np.abs(norm - 1)
    if norm.min() < 1e-6:
        raise MotionError(f"{path}: field {name!r} has a zero quaternion at frame {int(norm.argmin())} — "
                          "it cannot be repaired; fix the source")
    if off.max() > QUAT_TOLERANCE and not renormalise:
        raise MotionError(f"{path}: field {name!r} is not a unit quaternion (‖q‖ = {norm[off.argmax()]:.4g} at frame "
                          f"{int(off.argmax())}) — pass --renormalise to normalise it (recorded in the clip's repairs)")


def frame_rate(path: Path, name: str, value: Any, override: float | None) -> tuple[float, list[str]]:
    """The clip's fps: ``override`` (``--fps``) if given, else the file's ``value``; checked to be sane."""
    notes: list[str] = []
    file_fps = None
    if value is not None:
        try:
            file_fps = float(np.asarray(value, dtype=np.float64).reshape(-1)[0])
        except (TypeError, ValueError, IndexError):
            if override is None:
                raise MotionError(f"{path}: field {name!r} = {value!r} is not a number — pass --fps") from None
    if override is not None:
        if not np.isfinite(override) or not MIN_FPS <= override <= MAX_FPS:
            raise MotionError(f"{path}: --fps {override:g} is not a frame rate — give {MIN_FPS:g} ≤ fps ≤ {MAX_FPS:g}")
        if file_fps is not None and abs(file_fps - override) > 1e-9:
            notes.append(f"fps set to {override:g} by --fps (file field {name!r} says {file_fps:g})")
        return float(override), notes
    if file_fps is None:
        raise MotionError(f"{path}: field {name!r} (frame rate) is missing — pass --fps (e.g. --fps 30)")
    if not np.isfinite(file_fps) or not MIN_FPS <= file_fps <= MAX_FPS:
        raise MotionError(f"{path}: field {name!r} = {file_fps:g} is not a plausible frame rate — "
                          f"pass --fps with the real rate ({MIN_FPS:g} ≤ fps ≤ {MAX_FPS:g})")
    return file_fps, notes


def dof(path: Path, name: str, q: np.ndarray, spec, hint: str = "") -> None:
    """Check that ``q`` [T, k] has one column per joint of ``spec``; explain the common mismatches."""
    k, n = q.shape[1], spec.num_joints
    if k == n:
        return
    msg = f"{path}: field {name!r} has {k} joint columns but robot {spec.name!r} has {n} joints"
    if k == n - len(G1_WRISTS) and all(j in spec.joint_names for j in G1_WRISTS):
        msg += (f" — {k} = the {n}-DoF G1 without its 6 wrist joints (ASAP/PBHC 23-DoF): import it with "
                "--format asap_pkl, which fills the wrists with zeros")
    elif hint:
        msg += f" — {hint}"
    else:
        msg += " — pass --robot with the robot the motion was made for"
    raise MotionError(msg)


def xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    return np.concatenate([q[..., 3:], q[..., :3]], axis=-1)


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


@contextmanager
def atomic_write(path: str | Path, suffix: str = ""):
    """Yield a binary handle on a temporary file next to ``path``; it replaces ``path`` only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{secrets.token_hex(6)}{suffix}"
    try:
        with open(tmp, "xb") as handle:  # created with the umask's permissions, unlike mkstemp's 0600
            yield handle
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


CORRUPT = (OSError, EOFError, ValueError, TypeError, KeyError, IndexError, AttributeError, ImportError)


def corrupt(path: Path, exc: BaseException, kind: str) -> MotionError:
    return MotionError(f"{path}: cannot read it as {kind} ({type(exc).__name__}: {exc}) — "
                       "the file is truncated or corrupt, or not this format (pass --format to choose)")


LIMIT_TOL = 1e-6  # rad; below this an excursion is rounding (CSV files carry 6 decimals)


def limit_excess(joint_pos: np.ndarray, spec) -> np.ndarray:
    """[T, n] how far each joint is outside its range (rad, 0 inside)."""
    lo, hi = spec.joint_limits.T
    return np.maximum(np.maximum(lo - joint_pos, joint_pos - hi), 0.0)


def make_clip(path: Path, fmt: str, spec, joint_pos, root_pos, root_quat, fps: float, opts: ImportOptions, name: str,
              meta: dict | None = None, repairs: list[str] | None = None):
    """Validate and build the MotionClip (root_quat w,x,y,z); apply ``--clip-limits``; record provenance."""
    from xmorph.motion.clip import MotionClip

    meta = dict(meta or {})
    meta["source"] = str(path)
    meta["source_format"] = fmt
    if repairs:
        meta.setdefault("repairs", []).extend(repairs)
    joint_pos = np.asarray(joint_pos, dtype=np.float64)
    if opts.clip_limits and spec.num_joints:
        excess = limit_excess(joint_pos, spec)
        over = excess > LIMIT_TOL
        if over.any():
            worst = int(excess.max(0).argmax())
            lo, hi = spec.joint_limits.T
            joint_pos = np.clip(joint_pos, lo, hi)
            meta.setdefault("repairs", []).append(
                f"clamped {int(over.any(0).sum())} joints into their limits (--clip-limits; worst "
                f"{spec.joint_names[worst]} by {excess[:, worst].max():.4g} rad, {over.any(1).mean():.1%} of frames)")
    return MotionClip.from_arrays(joint_pos, root_pos, root_quat, robot=spec.name, joint_names=spec.joint_names,
                                  fps=fps, name=name, meta=meta, source=str(path), renormalise=opts.renormalise)


def load_pickle(path: Path) -> Any:
    """Unpickle ``path`` (plain pickle or joblib); cached on (path, mtime, size) so detection + import read it once.

    Pickles can run code when loaded: import only files you trust.
    """
    st = path.stat()
    return _load_pickle(str(path.resolve()), st.st_mtime_ns, st.st_size)


@lru_cache(maxsize=2)
def _load_pickle(path: str, mtime_ns: int, size: int) -> Any:
    import joblib

    try:
        return joblib.load(path)
    except Exception as exc:  # noqa: BLE001  (a corrupt pickle can raise almost anything)
        raise corrupt(Path(path), exc, "a pickle") from None


def load_npz(path: Path) -> dict[str, np.ndarray]:
    """All arrays of an ``.npz`` (no pickled objects); corrupt or truncated files raise MotionError."""
    import zipfile

    try:
        with np.load(path, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    except (zipfile.BadZipFile, *CORRUPT) as exc:
        if isinstance(exc, ValueError) and "allow_pickle" in str(exc):
            raise MotionError(f"{path}: the npz holds pickled Python objects, which xmorph does not load — "
                              "save plain arrays (numbers and strings) only") from None
        raise corrupt(path, exc, "an npz archive") from None


def load_npz_keys(path: Path) -> list[str]:
    """Array names of an ``.npz``; a corrupt or truncated archive raises MotionError."""
    import zipfile

    try:
        with np.load(path, allow_pickle=False) as f:
            return list(f.files)
    except (zipfile.BadZipFile, *CORRUPT) as exc:
        raise corrupt(path, exc, "an npz archive") from None


def npz_keys(path: Path) -> list[str]:
    """Array names of an ``.npz`` without reading them ([] if it is not a readable archive)."""
    import zipfile

    try:
        with np.load(path, allow_pickle=False) as f:
            return list(f.files)
    except (zipfile.BadZipFile, *CORRUPT):
        return []
