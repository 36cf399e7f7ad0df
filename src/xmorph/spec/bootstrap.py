"""``xmorph spec init``: a first robot YAML guessed from any MJCF (e.g. one from MuJoCo Menagerie).

Guesses, to be reviewed by the user: parts = unbranched chains of jointed bodies (a new part starts
at every branching), feet = leaf bodies (or their sites) near the lowest point of the default pose,
nominal height = root height above the lowest geom, gains from position actuators if present.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
import yaml

from xmorph.errors import SpecError


def bootstrap_robot_yaml(mjcf_path: str | Path, name: str, out_path: str | Path) -> str:
    """The text of a robot YAML for ``mjcf_path``, with ``mjcf`` written relative to ``out_path``'s folder."""
    mjcf_path = Path(mjcf_path).resolve()
    try:
        model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    except Exception as exc:
        raise SpecError(str(mjcf_path), "", f"MJCF does not compile: {exc}", "give a valid MJCF file") from None
    data = mujoco.MjData(model)
    data.qpos[:] = _home_qpos(model)
    mujoco.mj_forward(model, data)

    root = _root_body(model)
    joints = [model.joint(j).name for j in range(model.njnt)
              if int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))]
    if not joints:
        raise SpecError(str(mjcf_path), "", "no hinge or slide joints", "a robot needs actuated joints")
    unnamed = [j for j in joints if not j]
    if unnamed:
        raise SpecError(str(mjcf_path), "", "some joints have no name", "name every joint in the MJCF")
    free = any(int(t) == int(mujoco.mjtJoint.mjJNT_FREE) for t in model.jnt_type)
    feet = _guess_feet(model, data, root) if free else []
    parts = _chain_parts(model, root, feet)
    floor = _lowest_geom_z(model, data)
    nominal = float(data.xpos[root, 2] - floor) if free and np.isfinite(floor) else 0.0
    qpos = data.qpos
    default = {j: round(float(qpos[model.jnt_qposadr[model.joint(j).id]]), 4) for j in joints}
    kp, kd = _actuator_gains(model, joints)

    doc = {
        "name": name,
        "description": f"bootstrapped by `xmorph spec init` from {mjcf_path.name}: review parts, feet, gains",
        "mjcf": os.path.relpath(mjcf_path, Path(out_path).resolve().parent),
        "root_body": model.body(root).name,
        "parts": parts,
        "feet": feet,
        "end_effectors": {},
        **({"nominal_base_height": round(nominal, 4)} if free else {}),
        "default_pose": default,
        "control": {"kp": kp, "kd": kd, "action_scale": 0.25},
        "sim": {"dt": float(model.opt.timestep), "decimation": 4},
    }
    header = (f"# Robot spec bootstrapped from {mjcf_path.name} by `xmorph spec init`.\n"
              "# Guesses to review: part names and grouping, feet, end_effectors (empty), gains.\n"
              "# Then run `xmorph spec check` on this file and `xmorph spec show` to look at it.\n")
    return header + yaml.safe_dump(doc, sort_keys=False, width=110)


def _home_qpos(model: mujoco.MjModel) -> np.ndarray:
    for k in range(model.nkey):
        if model.key(k).name == "home":
            return model.key_qpos[k].copy()
    qpos = model.qpos0.copy()
    for j in range(model.njnt):  # clip qpos0 into the joint ranges
        if model.jnt_limited[j] and int(model.jnt_type[j]) != int(mujoco.mjtJoint.mjJNT_FREE):
            adr = model.jnt_qposadr[j]
            qpos[adr] = np.clip(qpos[adr], *model.jnt_range[j])
    return qpos


def _root_body(model: mujoco.MjModel) -> int:
    """The body carrying the free joint, else the first top-level body with joints below it."""
    for j in range(model.njnt):
        if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_FREE):
            return int(model.jnt_bodyid[j])
    tops = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    if not tops:
        raise SpecError("", "", "the MJCF has no body", "add a robot body under <worldbody>")
    return tops[0]


def _children(model: mujoco.MjModel, body: int) -> list[int]:
    return [b for b in range(1, model.nbody) if model.body_parentid[b] == body and b != body]


def _has_joints_below(model: mujoco.MjModel, body: int) -> bool:
    return model.body_jntnum[body] > 0 or any(_has_joints_below(model, c) for c in _children(model, body))


def _chain_parts(model: mujoco.MjModel, root: int, feet: list[str]) -> dict[str, list[str]]:
    """Unbranched chains of jointed bodies below ``root``, named from their joints' common prefix.

    A chain carrying a foot gets ``_leg``; one whose prefix is shared by another chain gets ``_arm``.
    """
    foot_joints = set()
    for foot in feet:
        b = model.body(foot).id if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, foot) >= 0 else model.site(foot).bodyid[0]
        while b > 0:
            if model.body_jntnum[b]:
                foot_joints.add(model.joint(model.body_jntadr[b]).name)
            b = model.body_parentid[b]
    chains: list[list[str]] = []

    def walk(body: int, chain: list[str] | None) -> None:
        if chain is not None and model.body_jntnum[body] > 0:
            chain.append(model.joint(model.body_jntadr[body]).name)
        branches = [c for c in _children(model, body) if _has_joints_below(model, c)]
        for child in branches:
            if len(branches) == 1 and chain is not None:
                walk(child, chain)
            else:
                new: list[str] = []
                chains.append(new)
                walk(child, new)

    walk(root, None)
    parts: dict[str, list[str]] = {}
    for chain in filter(None, chains):
        is_leg = bool(set(chain) & foot_joints)
        base = _common_prefix(chain) or ("leg" if is_leg else "arm")
        if is_leg and not base.endswith("leg"):
            base += "_leg"
        elif any(_common_prefix(other) == _common_prefix(chain) for other in chains if other is not chain):
            base += "_arm"
        name, k = base, 2
        while name in parts:
            name, k = f"{base}_{k}", k + 1
        parts[name] = chain
    return parts


def _common_prefix(names: list[str]) -> str:
    """Longest common '_'-separated prefix, e.g. FL_hip_joint, FL_thigh_joint → 'FL'."""
    split = [n.split("_") for n in names]
    out = []
    for tokens in zip(*split):
        if len(set(tokens)) != 1:
            break
        out.append(tokens[0])
    if len(names) > 1 and len(out) == min(len(s) for s in split):
        out = out[:-1]
    return "_".join(out).strip("_")


def _guess_feet(model: mujoco.MjModel, data: mujoco.MjData, root: int) -> list[str]:
    """Leaf bodies whose lowest collision geom is within 2 cm of the robot's lowest point.

    Each foot is named by the lowest site on that body if there is one, else by the body.
    """
    leaves = [b for b in range(1, model.nbody) if not _children(model, b) and b != root]
    floor = _lowest_geom_z(model, data)
    feet = []
    for b in leaves:
        if _lowest_geom_z(model, data, body=b) > floor + 0.02:
            continue
        sites = [s for s in range(model.nsite) if model.site_bodyid[s] == b and model.site(s).name]
        feet.append(model.site(min(sites, key=lambda s: data.site_xpos[s, 2])).name if sites else model.body(b).name)
    return feet


def _lowest_geom_z(model: mujoco.MjModel, data: mujoco.MjData, body: int | None = None) -> float:
    """Lowest world z of the bounding boxes of colliding robot geoms (of one ``body`` if given); inf if none."""
    low = np.inf
    for g in range(model.ngeom):
        b = model.geom_bodyid[g]
        if b == 0 or (body is not None and b != body) or not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        low = min(low, _geom_bottom(model, data, g))
    return low


def _geom_bottom(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> float:
    """World z of the lowest point of geom ``g`` (exact for spheres, capsules, cylinders, boxes)."""
    size, rot, z = model.geom_size[g], data.geom_xmat[g].reshape(3, 3), float(data.geom_xpos[g, 2])
    kind = int(model.geom_type[g])
    if kind == int(mujoco.mjtGeom.mjGEOM_SPHERE):
        return z - size[0]
    if kind == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
        return z - abs(rot[2, 2]) * size[1] - size[0]
    if kind == int(mujoco.mjtGeom.mjGEOM_CYLINDER):
        return z - abs(rot[2, 2]) * size[1] - size[0] * np.sqrt(max(0.0, 1 - rot[2, 2] ** 2))
    if kind == int(mujoco.mjtGeom.mjGEOM_BOX):
        return z - float(np.abs(rot[2]) @ size)
    centre = data.geom_xpos[g] + rot @ model.geom_aabb[g, :3]  # other shapes: their bounding box
    return float(centre[2] - np.abs(rot[2]) @ model.geom_aabb[g, 3:])


def _actuator_gains(model: mujoco.MjModel, joints: list[str]) -> tuple[dict, dict]:
    """kp/kd per joint from position actuators (gainprm, biasprm); placeholders 20 / 0.5 otherwise."""
    kp, kd = {}, {}
    for j in joints:
        jid = model.joint(j).id
        kp[j], kd[j] = 20.0, 0.5
        for a in range(model.nu):
            if model.actuator_trnid[a, 0] == jid and int(model.actuator_biastype[a]) == int(mujoco.mjtBias.mjBIAS_AFFINE):
                kp[j] = round(float(model.actuator_gainprm[a, 0]), 4)
                kd[j] = round(float(-model.actuator_biasprm[a, 2]), 4)
    if len(set(kp.values())) == 1:
        kp = next(iter(kp.values()))
    if len(set(kd.values())) == 1:
        kd = next(iter(kd.values()))
    return kp, kd
