"""``xmorph_npz``: xmorph's own clip file (see :meth:`MotionClip.save`): ``format="xmorph"``, ``version``, ``robot``,
``joint_names``, ``fps``, ``name``, ``meta`` (JSON), ``joint_pos`` (T,n) rad, ``root_pos`` (T,3) m,
``root_quat`` (T,4) w,x,y,z."""

from __future__ import annotations

import json
from pathlib import Path

from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.formats import register_exporter, register_importer
from xmorph.motion.formats._common import ImportOptions, array, field, frame_rate, limit_excess, load_npz, npz_keys


def _is_xmorph(path: Path) -> bool:
    return "format" in npz_keys(path)


@register_importer("xmorph_npz", (".npz",), sniff=_is_xmorph, description="xmorph's own clip npz")
def read_xmorph_npz(path: Path, opts: ImportOptions) -> list[MotionClip]:
    from xmorph.spec import load_robot

    data = load_npz(path)
    if str(data.get("format", "")) != "xmorph":
        raise MotionError(f"{path}: not an xmorph clip (no format=xmorph field) — pass --format for another importer")
    try:
        meta = json.loads(str(field(data, "meta", path, "metadata (JSON)", "xmorph")))
    except ValueError:
        raise MotionError(f"{path}: field 'meta' is not valid JSON — the file is corrupt; re-import the source") from None
    names = [str(j) for j in field(data, "joint_names", path, "joint names", "xmorph")]
    fps, _ = frame_rate(path, "fps", field(data, "fps", path, "frame rate", "xmorph"), None)
    clip = MotionClip.from_arrays(
        array(path, "joint_pos", field(data, "joint_pos", path, "joint angles (T,n)", "xmorph")),
        array(path, "root_pos", field(data, "root_pos", path, "root position (T,3)", "xmorph"), 3),
        array(path, "root_quat", field(data, "root_quat", path, "root quaternion w,x,y,z (T,4)", "xmorph"), 4),
        robot=str(field(data, "robot", path, "robot name", "xmorph")), joint_names=names, fps=fps,
        name=str(data.get("name", path.stem)), meta=meta, source=str(path), renormalise=opts.renormalise)
    if opts.robot is not None:
        spec = load_robot(opts.robot)
        if spec.name != clip.robot:
            raise MotionError(f"{path}: the clip is for robot {clip.robot!r}, not --robot {spec.name!r} — "
                              "an xmorph clip carries its robot; drop --robot")
    if opts.fps is not None:
        fps, notes = frame_rate(path, "fps", clip.fps, opts.fps)
        clip.fps = fps
        clip.meta.setdefault("repairs", []).extend(notes)
    if opts.clip_limits:
        import numpy as np
        import torch

        spec = load_robot(clip.robot)
        clip.check_robot(spec, str(path))
        q = clip.joint_pos.double().numpy()
        excess = limit_excess(q, spec)
        if (excess > 1e-6).any():
            lo, hi = spec.joint_limits.T
            clip.data["joint_pos"] = torch.as_tensor(np.clip(q, lo, hi), dtype=clip.joint_pos.dtype)
            clip.meta.setdefault("repairs", []).append(
                f"clamped {int((excess > 1e-6).any(0).sum())} joints into their limits (--clip-limits)")
    return [clip]


@register_exporter("xmorph_npz", ".npz", description="xmorph's own clip npz")
def write_xmorph_npz(clip: MotionClip, path: Path) -> Path:
    return clip.save(path)
