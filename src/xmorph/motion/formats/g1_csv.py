"""``g1_csv``: Unitree / LAFAN1 retargeting CSV.

No header; one row per frame; columns = root position x, y, z (m) + root quaternion **x, y, z, w** + one angle per
joint (rad) in the robot's MJCF joint order (G1: 36 = 7 + 29). No frame rate in the file: 30 FPS unless ``--fps``.
The exporter writes the same layout (the frame rate is lost: import with ``--fps`` unless it is 30).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.formats import register_exporter, register_importer
from xmorph.motion.formats._common import (
    ImportOptions,
    array,
    atomic_write,
    dof,
    frame_rate,
    make_clip,
    quaternion,
    wxyz_to_xyzw,
    xyzw_to_wxyz,
)

DEFAULT_FPS = 30.0


def _rows(path: Path) -> tuple[np.ndarray, list[str]]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise MotionError(f"{path}: not a text CSV (undecodable bytes) — is it a binary file? pass --format") from None
    notes = []
    lines = [(i + 1, line) for i, line in enumerate(text.splitlines()) if line.strip()]
    if not lines:
        raise MotionError(f"{path}: the CSV has no rows — the file is empty")
    rows = []
    for k, (lineno, line) in enumerate(lines):
        cells = [c.strip() for c in line.replace(";", ",").split(",")]
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            if k == 0:  # a header line: not in the Unitree layout, but harmless
                notes.append(f"skipped a header line ({line[:40]!r})")
                continue
            raise MotionError(f"{path}: line {lineno} has a non-numeric cell ({line[:60]!r}) — "
                              "the CSV is corrupt; every row must hold numbers only") from None
    if not rows:
        raise MotionError(f"{path}: the CSV has a header but no data rows")
    widths = {len(r) for r in rows}
    if len(widths) > 1:
        first = len(rows[0])
        bad = next(i for i, r in enumerate(rows) if len(r) != first)
        raise MotionError(f"{path}: row {bad + 1} has {len(rows[bad])} columns, row 1 has {first} — "
                          "the file is truncated or corrupt (cut it before that row)")
    return np.asarray(rows, dtype=np.float64), notes


@register_importer("g1_csv", (".csv", ".txt"), description="Unitree/LAFAN1 CSV: root xyz, quat xyzw, joints")
def read_g1_csv(path: Path, opts: ImportOptions):
    from xmorph.spec import load_robot

    spec = load_robot(opts.robot or "g1")
    data, notes = _rows(path)
    n = spec.num_joints
    if data.shape[1] != 7 + n:
        found = data.shape[1] - 7
        if found == n - 6 and spec.name == "g1":
            hint = (f"{data.shape[1]} = 7 + 23: a 23-DoF G1 (no wrists); this layout needs 7 + {n} = {7 + n} "
                    "columns — convert it to an ASAP pickle (--format asap_pkl fills the wrists) or add the 6 wrist "
                    "columns")
        else:
            hint = (f"{7 + n} = 7 root (xyz + quaternion xyzw) + {n} joints of {spec.name!r}; "
                    "pass --robot for another robot")
        raise MotionError(f"{path}: the CSV has {data.shape[1]} columns (root + {found} joints?) — expected {hint}")
    root, quat, joints = data[:, :3], data[:, 3:7], data[:, 7:]
    array(path, "columns 1-3 (root position)", root)
    array(path, "columns 4-7 (root quaternion x,y,z,w)", quat)
    array(path, f"columns 8-{7 + n} (joint angles)", joints)
    dof(path, "joint columns", joints, spec)
    quaternion(path, "columns 4-7 (root quaternion x,y,z,w)", quat, opts.renormalise)
    meta: dict = {}
    if opts.fps is None:
        fps = DEFAULT_FPS
        meta["flags"] = [f"fps not stored in the CSV: assumed {DEFAULT_FPS:g} (pass --fps if it differs)"]
    else:
        fps, _ = frame_rate(path, "--fps", None, opts.fps)
    return [make_clip(path, "g1_csv", spec, joints, root, xyzw_to_wxyz(quat), fps, opts, path.stem, meta=meta,
                      repairs=notes)]


@register_exporter("g1_csv", ".csv", description="Unitree/LAFAN1 CSV (no frame rate stored)")
def write_g1_csv(clip: MotionClip, path: Path) -> Path:
    rows = np.concatenate([clip.root_pos.double().numpy(), wxyz_to_xyzw(clip.root_quat.double().numpy()),
                           clip.joint_pos.double().numpy()], axis=1)
    with atomic_write(path, ".csv") as handle:
        np.savetxt(handle, rows, delimiter=",", fmt="%.9g")
    return path
