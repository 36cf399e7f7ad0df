"""``asap_pkl``: ASAP / PBHC (PHC-style) joblib pickle of G1 clips.

``{clip_name: {root_trans_offset (N,3) m, root_rot (N,4) quaternion x,y,z,w, dof (N,23) rad, fps, pose_aa,
smpl_joints, ...}}``. The 23 DoF are the 29-DoF G1 without its 6 wrist joints (left/right wrist roll, pitch, yaw),
otherwise in G1 order; on import the wrists are filled with zeros and flagged in ``meta['filled_joints']``.
Files with the full 29 DoF import as they are.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.formats import register_importer
from xmorph.motion.formats._common import (
    G1_WRISTS,
    ImportOptions,
    array,
    field,
    frame_rate,
    load_pickle,
    make_clip,
    quaternion,
    same_frames,
    xyzw_to_wxyz,
)

CLIP_KEYS = ("root_trans_offset", "root_rot", "dof")


def _is_asap(path: Path) -> bool:
    data = load_pickle(path)
    return (isinstance(data, dict) and bool(data)
            and all(isinstance(v, dict) and all(k in v for k in CLIP_KEYS) for v in data.values()))


def g1_23dof_names(spec) -> list[str]:
    """The 23 ASAP joints: the G1's MJCF joints without the 6 wrist joints, same order."""
    return [j for j in spec.joint_names if j not in G1_WRISTS]


@register_importer("asap_pkl", (".pkl", ".pickle", ".joblib"), sniff=_is_asap,
                   description="ASAP/PBHC joblib pickle {clip: {root_trans_offset, root_rot xyzw, dof (23|29)}}")
def read_asap_pkl(path: Path, opts: ImportOptions) -> list[MotionClip]:
    from xmorph.spec import load_robot

    data = load_pickle(path)
    if not isinstance(data, dict) or not data:
        raise MotionError(f"{path}: an ASAP pickle holds a non-empty dict of clips, this one holds "
                          f"{type(data).__name__} {'(empty)' if isinstance(data, dict) else ''} — pass --format")
    spec = load_robot(opts.robot or "g1")
    names = [str(k) for k in data]
    if opts.clip is not None and opts.clip not in names:
        raise MotionError(f"{path}: --clip {opts.clip!r} is not in the file — clips: {names}")
    clips = []
    for key, entry in data.items():
        name = str(key)
        if opts.clip is not None and name != opts.clip:
            continue
        where = f"clip {name!r} field"
        if not isinstance(entry, dict):
            raise MotionError(f"{path}: clip {name!r} is a {type(entry).__name__}, not a dict of arrays — "
                              "the file is not an ASAP motion pickle; pass --format")
        root = array(path, f"{name}/root_trans_offset",
                     field(entry, "root_trans_offset", path, f"{where} root position (N,3)", "ASAP"), 3)
        rot = array(path, f"{name}/root_rot", field(entry, "root_rot", path, f"{where} root quat xyzw (N,4)", "ASAP"), 4)
        q = array(path, f"{name}/dof", field(entry, "dof", path, f"{where} joint angles (N,23)", "ASAP"))
        same_frames(path, {"root_trans_offset": root, "root_rot": rot, "dof": q})
        fps, notes = frame_rate(path, f"{name}/fps", entry.get("fps"), opts.fps)
        quaternion(path, f"{name}/root_rot", rot, opts.renormalise)
        meta: dict = {"clip": name}
        reduced = g1_23dof_names(spec)
        if q.shape[1] == spec.num_joints:
            joint_pos = q
        elif q.shape[1] == len(reduced) and len(reduced) == spec.num_joints - len(G1_WRISTS):
            joint_pos = np.zeros((len(q), spec.num_joints))
            joint_pos[:, spec.joint_index(reduced)] = q
            meta["filled_joints"] = list(G1_WRISTS)
            notes.append(f"{len(reduced)}-DoF G1 → {spec.num_joints}: the 6 wrist joints (not in the file) set to 0 rad")
        elif len(reduced) == spec.num_joints - len(G1_WRISTS):
            raise MotionError(f"{path}: field {name}/dof has {q.shape[1]} joint columns — an ASAP G1 clip has "
                              f"{len(reduced)} (G1 without wrists) or {spec.num_joints}; the file is corrupt or for "
                              "another robot")
        else:
            raise MotionError(f"{path}: field {name}/dof has {q.shape[1]} joint columns but robot {spec.name!r} has "
                              f"{spec.num_joints} joints — ASAP pickles hold G1 clips: drop --robot (or --robot g1)")
        clips.append(make_clip(path, "asap_pkl", spec, joint_pos, root, xyzw_to_wxyz(rot), fps, opts, name,
                               meta=meta, repairs=notes))
    return clips
