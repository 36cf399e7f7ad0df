"""``mjlab_npz``: the mjlab / BeyondMimic motion-tracking training npz.

``fps`` ((1,) or scalar), ``joint_pos`` / ``joint_vel`` (T,n) rad, rad/s in MJCF joint order, ``body_pos_w`` (T,B,3) m,
``body_quat_w`` (T,B,4) **w,x,y,z**, ``body_lin_vel_w`` / ``body_ang_vel_w`` (T,B,3) m/s, rad/s, world frame, for the
robot's B bodies in MJCF order (world excluded). The root is body 0 (the pelvis for G1), or the robot's root body
when the file has ``body_names``. xmorph's exporter also writes ``body_names`` and ``joint_names``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from scipy.spatial.transform import Rotation

from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.formats import register_exporter, register_importer
from xmorph.motion.formats._common import (
    ImportOptions,
    array,
    atomic_write,
    dof,
    field,
    frame_rate,
    load_npz,
    make_clip,
    npz_keys,
    quaternion,
    same_frames,
)

FK_TOLERANCE = 0.01  # m; body_pos_w further than this from FK of joint_pos means a joint-order or robot mismatch


def _is_mjlab(path: Path) -> bool:
    keys = set(npz_keys(path))
    return {"joint_pos", "body_pos_w", "body_quat_w"} <= keys and "format" not in keys


def body_names(spec) -> list[str]:
    """The robot's bodies in MJCF order, world excluded (the ``B`` axis of body_pos_w)."""
    model = spec.robot_model
    return [model.body(b).name for b in range(1, model.nbody)]


def _fk(spec, clip_joint_pos, root_pos, root_quat, names):
    from xmorph.motion.fk import _fk as cached_fk

    fk = cached_fk(spec, tuple(names), torch.float64)
    with torch.no_grad():
        q = torch.as_tensor(clip_joint_pos, dtype=torch.float64)
        if spec.fixed_base:
            return fk(q)
        return fk(q, torch.as_tensor(root_pos, dtype=torch.float64), torch.as_tensor(root_quat, dtype=torch.float64))


@register_importer("mjlab_npz", (".npz",), sniff=_is_mjlab,
                   description="mjlab/BeyondMimic npz: fps, joint_pos, body_pos_w, body_quat_w wxyz (root = body 0)")
def read_mjlab_npz(path: Path, opts: ImportOptions) -> list[MotionClip]:
    from xmorph.spec import load_robot

    data = load_npz(path)
    robot = opts.robot or (str(data["robot"]) if "robot" in data else "g1")
    spec = load_robot(robot)
    q = array(path, "joint_pos", field(data, "joint_pos", path, "joint angles (T,n)", "mjlab"))
    pos = array(path, "body_pos_w", field(data, "body_pos_w", path, "body positions (T,B,3)", "mjlab"), 3, ndim=3)
    quat = array(path, "body_quat_w", field(data, "body_quat_w", path, "body quaternions w,x,y,z (T,B,4)", "mjlab"),
                 4, ndim=3)
    dof(path, "joint_pos", q, spec)
    same_frames(path, {"joint_pos": q, "body_pos_w": pos, "body_quat_w": quat})
    fps, notes = frame_rate(path, "fps", data.get("fps"), opts.fps)
    bodies = body_names(spec)
    names = [str(b) for b in data["body_names"]] if "body_names" in data else None
    if names is not None:
        if spec.root_body not in names:
            raise MotionError(f"{path}: field 'body_names' lacks the root body {spec.root_body!r} of robot "
                              f"{spec.name!r} (found {names[:4]}…) — pass --robot with the file's robot")
        root = names.index(spec.root_body)
    else:
        if pos.shape[1] != len(bodies):
            raise MotionError(f"{path}: field 'body_pos_w' has {pos.shape[1]} bodies but robot {spec.name!r} has "
                              f"{len(bodies)} — pass --robot with the file's robot")
        names, root = bodies, 0
    if pos.shape[1] != len(names) or quat.shape[1] != len(names):
        raise MotionError(f"{path}: body_pos_w / body_quat_w have {pos.shape[1]} / {quat.shape[1]} bodies, "
                          f"'body_names' {len(names)} — the file is inconsistent")
    root_pos, root_quat = pos[:, root], quat[:, root]
    quaternion(path, f"body_quat_w[:, {root}] (root {names[root]!r})", root_quat, opts.renormalise)
    # Check the joints against the stored body positions: catches Isaac Lab joint order or another robot.
    known = [b for b in names if b in bodies]
    if known:
        unit = root_quat / np.linalg.norm(root_quat, axis=-1, keepdims=True)
        fk = _fk(spec, q, root_pos, unit, known).pos.numpy()
        err = np.linalg.norm(fk - pos[:, [names.index(b) for b in known]], axis=-1)
        if err.max() > FK_TOLERANCE:
            worst = known[int(err.max(0).argmax())]
            raise MotionError(f"{path}: body_pos_w disagrees with FK of joint_pos by up to {err.max():.3f} m "
                              f"(body {worst!r}) — joint_pos is not in robot {spec.name!r}'s MJCF joint order "
                              "(Isaac Lab order?) or the file is for another robot; pass --robot or reorder joint_pos")
    meta = {"root_body": names[root]}
    return [make_clip(path, "mjlab_npz", spec, q, root_pos, root_quat, fps, opts, path.stem, meta=meta,
                      repairs=notes)]


def angular_velocity(rot: np.ndarray, fps: float) -> np.ndarray:
    """World angular velocity [T, K, 3] (rad/s) of rotations [T, K, 3, 3]: central differences, one-sided at the ends."""
    t = len(rot)
    prev = np.maximum(np.arange(t) - 1, 0)
    nxt = np.minimum(np.arange(t) + 1, t - 1)
    rel = np.einsum("tkij,tklj->tkil", rot[nxt], rot[prev])  # R_next R_prev^T, world frame
    rv = Rotation.from_matrix(rel.reshape(-1, 3, 3)).as_rotvec().reshape(rot.shape[:-1])
    return rv * (fps / (nxt - prev).reshape(-1, 1, 1))


def _continuous(q: np.ndarray) -> np.ndarray:
    """Flip quaternion signs [T, K, 4] so consecutive frames lie in the same hemisphere (frame 0 has w ≥ 0)."""
    q = q.copy()
    for t in range(1, len(q)):
        flip = (q[t] * q[t - 1]).sum(-1) < 0
        q[t, flip] *= -1
    return q


@register_exporter("mjlab_npz", ".npz", description="mjlab/BeyondMimic npz with FK of all bodies")
def write_mjlab_npz(clip: MotionClip, path: Path) -> Path:
    from xmorph.spec import load_robot

    spec = load_robot(clip.robot)
    clip.check_robot(spec, str(path))
    names = body_names(spec)
    q = clip.joint_pos.double().numpy()
    root_pos, root_quat = clip.root_pos.double().numpy(), clip.root_quat.double().numpy()
    result = _fk(spec, q, root_pos, root_quat, names)
    pos, rot = result.pos.numpy(), result.rot.numpy()
    quat = Rotation.from_matrix(rot.reshape(-1, 3, 3)).as_quat(canonical=True, scalar_first=True).reshape(*rot.shape[:-2], 4)
    quat = _continuous(quat)
    if spec.root_body in names and not spec.fixed_base:  # the root keeps the clip's own quaternion (exact, same sign)
        quat[:, names.index(spec.root_body)] = root_quat
    dt = 1.0 / clip.fps
    payload = {
        "fps": np.array([clip.fps]),
        "joint_pos": q,
        "joint_vel": np.gradient(q, dt, axis=0),
        "body_pos_w": pos,
        "body_quat_w": quat,
        "body_lin_vel_w": np.gradient(pos, dt, axis=0),
        "body_ang_vel_w": angular_velocity(rot, clip.fps),
        "body_names": np.array(names),
        "joint_names": np.array(clip.joint_names),
        "robot": np.array(clip.robot),
    }
    with atomic_write(path, ".npz") as handle:
        np.savez(handle, **payload)
    return path
