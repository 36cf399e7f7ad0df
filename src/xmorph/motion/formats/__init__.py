"""Motion file formats: importers and exporters registered by name, with detection by extension and content.

Importers: ``g1_csv``, ``gmr_pkl``, ``asap_pkl``, ``mjlab_npz``, ``xmorph_npz``.
Exporters: ``xmorph_npz``, ``gmr_pkl``, ``mjlab_npz``. See docs/motion-formats.md for the fields of each.

An importer is ``read(path, opts: ImportOptions) -> list[MotionClip]`` (most files hold one clip); an exporter is
``write(clip, path) -> Path`` and writes atomically. Add a format with :func:`register_importer` /
:func:`register_exporter` in a module imported below.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.formats._common import ImportOptions, check_nonempty, load_npz_keys, npz_keys


@dataclass(frozen=True)
class Importer:
    name: str
    read: Callable[[Path, ImportOptions], list[MotionClip]]
    extensions: tuple[str, ...]
    sniff: Callable[[Path], bool] | None  # content check when several importers share an extension
    description: str


@dataclass(frozen=True)
class Exporter:
    name: str
    write: Callable[[MotionClip, Path], Path]
    extension: str
    description: str


IMPORTERS: dict[str, Importer] = {}
EXPORTERS: dict[str, Exporter] = {}


def register_importer(name: str, extensions: tuple[str, ...], sniff: Callable[[Path], bool] | None = None,
                      description: str = ""):
    def deco(fn):
        IMPORTERS[name] = Importer(name, fn, tuple(e.lower() for e in extensions), sniff, description)
        return fn
    return deco


def register_exporter(name: str, extension: str, description: str = ""):
    def deco(fn):
        EXPORTERS[name] = Exporter(name, fn, extension, description)
        return fn
    return deco


_MAGIC = {b"PK\x03\x04": ".npz", b"\x80": ".pkl"}
_UNSUPPORTED = {
    ".bvh": "a BVH human skeleton",
    ".fbx": "an FBX human skeleton",
    ".c3d": "C3D marker data",
}


def detect_format(path: str | Path) -> str:
    """The importer name for ``path``: by extension, then by content when an extension is shared."""
    path = Path(path)
    check_nonempty(path)
    ext = path.suffix.lower()
    if ext in _UNSUPPORTED:
        raise MotionError(f"{path}: {_UNSUPPORTED[ext]} is human motion, not robot motion — retarget it to the robot "
                          "first (e.g. with GMR), then import the result; importable: " + ", ".join(IMPORTERS))
    candidates = [f for f in IMPORTERS.values() if ext in f.extensions]
    if not candidates:
        with open(path, "rb") as handle:
            head = handle.read(4)
        guess = next((e for magic, e in _MAGIC.items() if head.startswith(magic)), ".csv")
        candidates = [f for f in IMPORTERS.values() if guess in f.extensions]
    if any(".npz" in f.extensions for f in candidates):
        load_npz_keys(path)  # a truncated or corrupt archive: say so, rather than "unknown format"
    for fmt in candidates:
        if fmt.sniff is None or fmt.sniff(path):
            return fmt.name
    if {"poses", "trans"} <= set(npz_keys(path)):
        raise MotionError(f"{path}: an SMPL/AMASS npz (poses, trans) is human motion, not robot motion — retarget it "
                          "to the robot first (e.g. with GMR), then import the result")
    raise MotionError(f"{path}: not a motion file of a known format (tried {', '.join(f.name for f in candidates)}) — "
                      f"pass --format, one of {', '.join(IMPORTERS)}")


def import_motion(path: str | Path, fmt: str | None = None, opts: ImportOptions | None = None,
                  **options) -> tuple[str, list[MotionClip]]:
    """Read ``path`` (format ``fmt`` or detected) into clips; returns ``(format name, clips)``.

    ``options`` are :class:`ImportOptions` fields (robot, fps, renormalise, clip_limits, clip).
    """
    path = Path(path)
    opts = opts or ImportOptions(**options)
    if fmt is None:
        fmt = detect_format(path)
    elif fmt not in IMPORTERS:
        raise MotionError(f"{path}: --format {fmt!r} is not an import format — use one of {', '.join(IMPORTERS)}")
    else:
        check_nonempty(path)
    clips = IMPORTERS[fmt].read(path, opts)
    if opts.clip is not None:
        picked = [c for c in clips if c.name == opts.clip]
        if not picked:
            raise MotionError(f"{path}: --clip {opts.clip!r} is not in the file — clips: {[c.name for c in clips]}")
        clips = picked
    if not clips:
        raise MotionError(f"{path}: the file holds no clips — nothing to import")
    return fmt, clips


def export_motion(clip: MotionClip, path: str | Path, fmt: str) -> Path:
    """Write ``clip`` to ``path`` in format ``fmt`` (atomically)."""
    if fmt not in EXPORTERS:
        raise MotionError(f"{path}: --to {fmt!r} is not an export format — use one of {', '.join(EXPORTERS)}")
    return EXPORTERS[fmt].write(clip, Path(path))


# The format modules register themselves on import (order = detection order for shared extensions).
from xmorph.motion.formats import asap_pkl, g1_csv, gmr_pkl, mjlab_npz, xmorph_npz  # noqa: E402, F401

__all__ = ["EXPORTERS", "IMPORTERS", "ImportOptions", "detect_format", "export_motion", "import_motion",
           "register_exporter", "register_importer"]
