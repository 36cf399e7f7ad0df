"""``gmr_pkl``: the pickle GMR (General Motion Retargeting) writes, also read by the X-Morph authors' code.

A dict ``{fps, root_pos (T,3) m, root_rot (T,4) quaternion x,y,z,w, dof_pos (T,n) rad (MJCF joint order),
local_body_pos (None or (T,B,3)), link_body_list (None or B names)}``. The robot is not in the file: ``--robot``
(default ``g1``).
"""

from __future__ import annotations

import pickle
from pathlib import Path

from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.formats import register_exporter, register_importer
from xmorph.motion.formats._common import (
    ImportOptions,
    array,
    atomic_write,
    dof,
    field,
    frame_rate,
    load_pickle,
    make_clip,
    quaternion,
    same_frames,
    wxyz_to_xyzw,
    xyzw_to_wxyz,
)

KEYS = ("root_pos", "root_rot", "dof_pos")


def _is_gmr(path: Path) -> bool:
    data = load_pickle(path)
    return isinstance(data, dict) and all(k in data for k in KEYS)


@register_importer("gmr_pkl", (".pkl", ".pickle"), sniff=_is_gmr,
                   description="GMR pickle: fps, root_pos, root_rot xyzw, dof_pos")
def read_gmr_pkl(path: Path, opts: ImportOptions) -> list[MotionClip]:
    from xmorph.spec import load_robot

    data = load_pickle(path)
    if not isinstance(data, dict):
        raise MotionError(f"{path}: a GMR pickle holds a dict, this one holds {type(data).__name__} — "
                          "pass --format for another importer")
    spec = load_robot(opts.robot or "g1")
    root_pos = array(path, "root_pos", field(data, "root_pos", path, "root position (T,3)", "GMR"), 3)
    root_rot = array(path, "root_rot", field(data, "root_rot", path, "root quaternion x,y,z,w (T,4)", "GMR"), 4)
    dof_pos = array(path, "dof_pos", field(data, "dof_pos", path, "joint angles (T,n)", "GMR"))
    dof(path, "dof_pos", dof_pos, spec)
    same_frames(path, {"root_pos": root_pos, "root_rot": root_rot, "dof_pos": dof_pos})
    fps, notes = frame_rate(path, "fps", data.get("fps"), opts.fps)
    quaternion(path, "root_rot", root_rot, opts.renormalise)
    meta = {}
    if data.get("link_body_list") is not None:
        meta["link_body_list"] = [str(b) for b in data["link_body_list"]]
    return [make_clip(path, "gmr_pkl", spec, dof_pos, root_pos, xyzw_to_wxyz(root_rot), fps, opts, path.stem,
                      meta=meta, repairs=notes)]


@register_exporter("gmr_pkl", ".pkl", description="GMR pickle (fps, root_pos, root_rot xyzw, dof_pos)")
def write_gmr_pkl(clip: MotionClip, path: Path) -> Path:
    fps = int(round(clip.fps)) if abs(clip.fps - round(clip.fps)) < 1e-9 else float(clip.fps)
    payload = {
        "fps": fps,
        "root_pos": clip.root_pos.double().numpy().copy(),
        "root_rot": wxyz_to_xyzw(clip.root_quat.double().numpy()),
        "dof_pos": clip.joint_pos.double().numpy().copy(),
        "local_body_pos": None,
        "link_body_list": None,
    }
    with atomic_write(path, ".pkl") as handle:
        pickle.dump(payload, handle, protocol=pickle.HIGHEST_PROTOCOL)
    return path

