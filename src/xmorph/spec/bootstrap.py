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
    parts = _chain_parts(model, root)
    feet = _guess_feet(model, data, root) if free else []
    floor = _lowest_geom_z(model, data)
    nominal = float(data.xpos[root, 2] - floor) if free else 0.0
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


def _chain_parts(model: mujoco.MjModel, root: int) -> dict[str, list[str]]:
    """Unbranched chains of jointed bodies below ``root``, each named from its joints' common prefix."""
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
        base = _common_prefix(chain) or chain[0]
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
    """Leaf bodies (or a site on them) within 5 cm of the lowest leaf, below the root."""
    leaves = [b for b in range(1, model.nbody) if not _children(model, b) and b != root]
    if not leaves:
        return []
    low = min(data.xpos[b, 2] for b in leaves)
    feet = []
    for b in leaves:
        if data.xpos[b, 2] <= low + 0.05 and data.xpos[b, 2] < data.xpos[root, 2] - 0.05:
            sites = [model.site(s).name for s in range(model.nsite) if model.site_bodyid[s] == b and model.site(s).name]
            feet.append(sites[0] if sites else model.body(b).name)
    return feet


def _lowest_geom_z(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Lowest world z of any robot geom's bounding box (ignoring world-attached geoms such as floors)."""
    low = np.inf
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == 0:
            continue
        half = model.geom_aabb[g, 3:]
        rot = data.geom_xmat[g].reshape(3, 3)
        centre = data.geom_xpos[g] + rot @ model.geom_aabb[g, :3]
        low = min(low, float(centre[2] - np.abs(rot[2]) @ half))
    return 0.0 if not np.isfinite(low) else low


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
