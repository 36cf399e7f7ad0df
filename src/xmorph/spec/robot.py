"""RobotSpec: a robot's morphology, control and simulation settings, loaded from ``specs/robots/*.yaml``.

Everything is by name: joints, parts, feet and end-effectors are checked against the compiled MJCF,
and the joint order is the MJCF's. See ``docs/specs.md`` for the format, key by key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from xmorph.errors import SpecError, closest
from xmorph.sim import mjcf as mjcf_io
from xmorph.spec.joint_maps import resolve_joint_map
from xmorph.spec.paths import find_spec
from xmorph.spec.yaml_io import Fields, read_yaml

ROBOT_KEYS = ("name", "description", "mjcf", "compose", "root_body", "parts", "feet", "end_effectors",
              "nominal_base_height", "default_pose", "control", "sim")
CONTROL_KEYS = ("kp", "kd", "effort_limit", "action_scale")
SIM_KEYS = ("dt", "decimation", "integrator")
INTEGRATORS = ("euler", "implicitfast", "implicit", "rk4")
COMPOSE_KEYS = ("base", "mounts")
MOUNT_KEYS = ("robot", "body", "pos", "quat", "prefix", "name")


@dataclass(frozen=True)
class Mount:
    """A child robot fixed to a body of the base robot (composition), e.g. a Z1 arm on a B2's back.

    ``pos`` [3] (m) and ``quat`` [4] (w,x,y,z) place the child's root in the frame of ``body``;
    the child's names become ``<prefix>/<name>``.
    """

    robot: "RobotSpec"
    body: str
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float]
    prefix: str
    name: str


@dataclass(eq=False)
class RobotSpec:
    """A fully resolved robot spec. Arrays are in MJCF joint order, shape [n]; angles in rad, SI units.

    Attributes:
        joint_names: actuated joints, MJCF order.
        joint_limits: [n, 2] lower/upper (rad).
        parts: semantic part name → its joints (names).
        feet: contact points (site or body names), e.g. ``FL_foot``.
        end_effectors: semantic name → point (site or body name).
        nominal_base_height: standing height of the root body above the floor (m); 0 for fixed-base arms.
        default_pose: [n] standing joint positions (rad).
        kp, kd, effort_limit: [n] PD gains (N·m/rad, N·m·s/rad) and torque limits (N·m).
        action_scale: [n] policy action → joint target offset (rad per unit).
        sim_dt, decimation: physics step (s) and physics steps per control step.
        integrator: MuJoCo integrator name (``implicitfast`` by default, as mjlab / MuJoCo Playground).
    """

    name: str
    file: Path
    root_body: str
    fixed_base: bool
    joint_names: list[str]
    joint_limits: np.ndarray
    parts: dict[str, list[str]]
    feet: list[str]
    end_effectors: dict[str, str]
    nominal_base_height: float
    default_pose: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    effort_limit: np.ndarray
    action_scale: np.ndarray
    sim_dt: float
    decimation: int
    integrator: str = "implicitfast"
    description: str = ""
    mjcf_path: Path | None = None
    base: "RobotSpec | None" = None
    mounts: tuple[Mount, ...] = ()
    warnings: list[str] = field(default_factory=list)

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    @property
    def control_dt(self) -> float:
        return self.sim_dt * self.decimation

    def joint_index(self, names: list[str]) -> list[int]:
        """Indices of joint ``names`` in MJCF order."""
        return [self.joint_names.index(n) for n in names]

    def mjcf(self):
        """A fresh ``dm_control.mjcf.RootElement`` of the robot alone (composed for composites)."""
        if self.mjcf_path is not None:
            return mjcf_io.load_mjcf(self.mjcf_path, self.file, "mjcf")
        root = self.base.mjcf()
        for mount in self.mounts:
            mjcf_io.attach(root, mount.robot.mjcf(), mount.body, mount.pos, mount.quat, mount.prefix, mount.name,
                           self.file, "compose.mounts")
        root.model = self.name
        return root

    @cached_property
    def robot_model(self) -> mujoco.MjModel:
        """The robot alone (no floor), compiled; for kinematics and inspection."""
        return mjcf_io.compile_mjcf(self.mjcf(), self.file, "mjcf")

    @property
    def points(self) -> list[str]:
        """All named points: feet, then end-effector points not already among the feet."""
        return self.feet + [p for p in self.end_effectors.values() if p not in self.feet]

    @property
    def total_mass(self) -> float:
        return float(self.robot_model.body_mass.sum())

    def summary(self) -> dict[str, Any]:
        """Plain-data description for ``xmorph spec info``."""
        return {
            "name": self.name, "file": str(self.file), "root_body": self.root_body, "fixed_base": self.fixed_base,
            "num_joints": self.num_joints, "total_mass_kg": round(self.total_mass, 4),
            "nominal_base_height_m": self.nominal_base_height, "sim_dt_s": self.sim_dt, "decimation": self.decimation,
            "integrator": self.integrator,
            "joints": [
                {"name": n, "lower": float(lo), "upper": float(hi), "default": float(d), "kp": float(p),
                 "kd": float(v), "effort_limit": float(e), "action_scale": float(s)}
                for n, (lo, hi), d, p, v, e, s in zip(self.joint_names, self.joint_limits, self.default_pose,
                                                      self.kp, self.kd, self.effort_limit, self.action_scale)
            ],
            "parts": self.parts, "feet": self.feet, "end_effectors": self.end_effectors,
            "mounts": [{"robot": m.robot.name, "body": m.body, "pos": list(m.pos), "quat": list(m.quat),
                        "prefix": m.prefix} for m in self.mounts],
            "warnings": self.warnings,
        }


def load_robot(name_or_path: str | Path, referrer: str = "", key: str = "") -> RobotSpec:
    """Load and validate a robot spec by name (search path) or path. Raises :class:`SpecError`."""
    path = find_spec("robots", name_or_path, referrer, key)
    return _load(path)


_CACHE: dict[tuple[Path, float], RobotSpec] = {}


def _load(path: Path) -> RobotSpec:
    stamp = (path, path.stat().st_mtime)
    if stamp not in _CACHE:
        _CACHE[stamp] = _build(path)
    return _CACHE[stamp]


def _build(path: Path) -> RobotSpec:
    top = Fields(read_yaml(path), path, "", ROBOT_KEYS)
    file = str(path)
    name = top.get("name", str, fix="give the robot a name, e.g. name: go2")
    if top.has("mjcf") == top.has("compose"):
        raise SpecError(file, "mjcf", "give exactly one of 'mjcf' (a file) or 'compose' (base + mounts)",
                        "e.g. mjcf: assets/go2/go2.xml")
    base, mounts, mjcf_path = None, (), None
    if top.has("mjcf"):
        mjcf_path = (path.parent / top.get("mjcf", str)).resolve()
    else:
        base, mounts = _compose(top, path)
    spec = RobotSpec(name=name, file=path, root_body="", fixed_base=False, joint_names=[],
                     joint_limits=np.zeros((0, 2)), parts={}, feet=[], end_effectors={}, nominal_base_height=0.0,
                     default_pose=np.zeros(0), kp=np.zeros(0), kd=np.zeros(0), effort_limit=np.zeros(0),
                     action_scale=np.zeros(0), sim_dt=0.0, decimation=1,
                     description=top.get("description", str, ""), mjcf_path=mjcf_path, base=base, mounts=mounts)
    model = spec.robot_model
    _fill_from_model(spec, top, model)
    return spec


def _compose(top: Fields, path: Path) -> tuple[RobotSpec, tuple[Mount, ...]]:
    comp = Fields(top.data["compose"], path, "compose", COMPOSE_KEYS)
    base = load_robot(comp.get("base", str, fix="name the base robot, e.g. base: b2"), str(path), "compose.base")
    raw_mounts = comp.get("mounts", list, fix="list the mounted robots")
    mounts = []
    for i, raw in enumerate(raw_mounts):
        m = Fields(raw, path, f"compose.mounts[{i}]", MOUNT_KEYS)
        child = load_robot(m.get("robot", str), str(path), m.key("robot"))
        if not child.fixed_base:
            raise m.error("robot", f"{child.name!r} has a floating base", "mount only fixed-base robots (arms)")
        pos = _vector(m, "pos", 3, [0.0, 0.0, 0.0])
        quat = _vector(m, "quat", 4, [1.0, 0.0, 0.0, 0.0])
        norm = float(np.linalg.norm(quat))
        if norm < 1e-6:
            raise m.error("quat", f"zero quaternion {quat}", "give a unit quaternion w,x,y,z")
        prefix = m.get("prefix", str, child.name)
        mounts.append(Mount(child, m.get("body", str), tuple(pos), tuple(float(q) / norm for q in quat), prefix,
                            m.get("name", str, f"{prefix}_mount")))
    return base, tuple(mounts)


def _vector(fields: Fields, key: str, n: int, default: list[float]) -> list[float]:
    value = fields.get(key, list, default)
    if len(value) != n or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        raise fields.error(key, f"expected {n} numbers, got {value!r}")
    return [float(v) for v in value]


def _model_joints(model: mujoco.MjModel) -> tuple[list[str], bool]:
    """Actuated-joint candidates (hinge/slide) in MJCF order, and whether the model has a free joint."""
    names, free = [], False
    for j in range(model.njnt):
        kind = int(model.jnt_type[j])
        if kind == int(mujoco.mjtJoint.mjJNT_FREE):
            free = True
        elif kind in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            names.append(model.joint(j).name)
    return names, free


def _inherited(spec: RobotSpec) -> dict[str, Any]:
    """Defaults a composite inherits from its base and mounts (prefixed names)."""
    if spec.base is None:
        return {}
    parts = dict(spec.base.parts)
    feet = list(spec.base.feet)
    ees = dict(spec.base.end_effectors)
    arrays = {k: {n: float(v) for n, v in zip(spec.base.joint_names, getattr(spec.base, k))}
              for k in ("default_pose", "kp", "kd", "effort_limit", "action_scale")}
    for mount in spec.mounts:
        child, p = mount.robot, mount.prefix
        for part, joints in child.parts.items():
            parts[part if part not in parts else f"{p}_{part}"] = [f"{p}/{j}" for j in joints]
        feet += [f"{p}/{f}" for f in child.feet]
        for ee, point in child.end_effectors.items():
            ees[ee if ee not in ees else f"{p}_{ee}"] = f"{p}/{point}"
        for k in arrays:
            arrays[k].update({f"{p}/{n}": float(v) for n, v in zip(child.joint_names, getattr(child, k))})
    return {"parts": parts, "feet": feet, "end_effectors": ees, "arrays": arrays,
            "nominal_base_height": spec.base.nominal_base_height, "sim_dt": spec.base.sim_dt,
            "decimation": spec.base.decimation, "integrator": spec.base.integrator, "root_body": spec.base.root_body}


def _fill_from_model(spec: RobotSpec, top: Fields, model: mujoco.MjModel) -> None:
    file = str(spec.file)
    inherit = _inherited(spec)
    joints, free = _model_joints(model)
    if not joints:
        raise SpecError(file, "mjcf", "the MJCF has no hinge or slide joints", "a robot needs actuated joints")
    spec.joint_names, spec.fixed_base = joints, not free
    bodies = [model.body(b).name for b in range(1, model.nbody)]
    sites = [model.site(s).name for s in range(model.nsite)]
    clash = sorted(set(bodies) & set(sites))
    if clash:
        raise SpecError(file, "mjcf", f"body and site share the name {clash[0]!r}",
                        "rename the site: FK addresses bodies and sites by one name space")

    # root body
    spec.root_body = top.get("root_body", str, inherit.get("root_body", ...), fix="name the MJCF root body")
    if spec.root_body not in bodies:
        raise top.error("root_body", f"{spec.root_body!r} is not a body of the MJCF", closest(spec.root_body, bodies))
    root_id = model.body(spec.root_body).id
    if model.body_parentid[root_id] != 0:
        raise top.error("root_body", f"{spec.root_body!r} is not a top-level body", "name the body under <worldbody>")
    if free and int(model.jnt_type[model.body_jntadr[root_id]]) != int(mujoco.mjtJoint.mjJNT_FREE):
        raise top.error("root_body", f"the free joint is not on {spec.root_body!r}", "put <freejoint/> on the root body")

    # kinematic structure that pytorch-kinematics reproduces exactly
    for j in joints:
        jid = model.joint(j).id
        if np.abs(model.jnt_pos[jid]).max() > 1e-9:
            raise SpecError(file, "mjcf", f"joint {j!r} has pos={model.jnt_pos[jid].round(6).tolist()} ≠ 0",
                            "move the offset into its body's pos (pytorch-kinematics misplaces offset joints)")
        if model.body_jntnum[model.jnt_bodyid[jid]] > 1:
            raise SpecError(file, "mjcf", f"body {model.body(model.jnt_bodyid[jid]).name!r} has several joints",
                            "give each joint its own body (one joint per body)")

    # joint limits
    limits = np.array([model.joint(j).range for j in joints], dtype=np.float64)
    for j, (lo, hi) in zip(joints, limits):
        jid = model.joint(j).id
        if not model.jnt_limited[jid]:
            raise SpecError(file, "mjcf", f"joint {j!r} has no range", "give it range=\"lower upper\" in the MJCF")
        if not lo < hi:
            raise SpecError(file, "mjcf", f"joint {j!r} has range [{lo}, {hi}] not ordered", "lower < upper")
    spec.joint_limits = limits
    _check_actuators(spec, model)

    # parts
    spec.parts = _parts(top, joints, inherit.get("parts", {}))
    covered = {j for js in spec.parts.values() for j in js}
    left = [j for j in joints if j not in covered]
    if left:
        spec.warnings.append(f"joints in no part: {left}")

    # contact points and end-effectors
    points = set(bodies) | set(sites)
    spec.feet = top.names("feet", inherit.get("feet", []))
    for i, foot in enumerate(spec.feet):
        if foot not in points:
            raise top.error(f"feet[{i}]", f"{foot!r} is no site or body of the MJCF", closest(foot, sorted(points)))
    ees = top.get("end_effectors", dict, inherit.get("end_effectors", {}))
    if spec.base is not None and top.has("end_effectors"):
        ees = {**inherit["end_effectors"], **ees}
    for ee, point in ees.items():
        if not isinstance(point, str) or point not in points:
            raise top.error(f"end_effectors.{ee}", f"{point!r} is no site or body of the MJCF",
                            closest(str(point), sorted(points)))
    spec.end_effectors = {str(k): v for k, v in ees.items()}

    # standing height, default pose, control, sim
    nominal = inherit.get("nominal_base_height", ... if free else 0.0)
    spec.nominal_base_height = top.number("nominal_base_height", nominal, positive=free)
    spec.default_pose = _joint_values(top, "default_pose", joints, inherit, _keyframe_pose(model, joints))
    for j, q, (lo, hi) in zip(joints, spec.default_pose, limits):
        if not lo - 1e-9 <= q <= hi + 1e-9:
            raise top.error(f"default_pose.{j}", f"{q:.4f} rad is outside the joint range [{lo:.4f}, {hi:.4f}]",
                            "give a value inside the range")
    ctrl = Fields(top.data.get("control", {}), spec.file, "control", CONTROL_KEYS)
    spec.kp = _joint_values(ctrl, "kp", joints, inherit, None, sign="positive")
    spec.kd = _joint_values(ctrl, "kd", joints, inherit, None, sign="nonnegative")
    spec.effort_limit = _joint_values(ctrl, "effort_limit", joints, inherit, _actuator_effort(model, joints),
                                      sign="positive")
    spec.action_scale = _joint_values(ctrl, "action_scale", joints, inherit, np.full(len(joints), 0.25),
                                      sign="positive")
    sim = Fields(top.data.get("sim", {}), spec.file, "sim", SIM_KEYS)
    spec.sim_dt = sim.number("dt", inherit.get("sim_dt", float(model.opt.timestep)), positive=True)
    decimation = sim.get("decimation", int, inherit.get("decimation", 4))
    if decimation < 1:
        raise sim.error("decimation", f"must be ≥ 1, got {decimation}", "e.g. 4 (50 Hz control at dt 0.005)")
    spec.decimation = decimation
    spec.integrator = sim.get("integrator", str, inherit.get("integrator", "implicitfast"))
    if spec.integrator not in INTEGRATORS:
        raise sim.error("integrator", f"unknown integrator {spec.integrator!r}", f"valid: {', '.join(INTEGRATORS)}")


def _check_actuators(spec: RobotSpec, model: mujoco.MjModel) -> None:
    actuated = {}
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT):
            actuated[model.joint(model.actuator_trnid[a, 0]).name] = a
    missing = [j for j in spec.joint_names if j not in actuated]
    if missing:
        raise SpecError(str(spec.file), "mjcf", f"joints without an actuator: {missing}",
                        "add <position joint=\"...\"/> actuators named like the joints")


def _parts(top: Fields, joints: list[str], inherited: dict[str, list[str]]) -> dict[str, list[str]]:
    raw = top.get("parts", dict, inherited, fix="map part names to joint lists")
    if top.has("parts") and inherited:
        raw = {**inherited, **raw}
    parts, owner = {}, {}
    for part, members in raw.items():
        key = f"parts.{part}"
        if isinstance(members, str):
            members = [members]
        if not isinstance(members, list) or not members:
            raise SpecError(top.file, key, f"expected a non-empty list of joint names, got {members!r}")
        for i, joint in enumerate(members):
            if joint not in joints:
                raise SpecError(top.file, f"{key}[{i}]", f"{joint!r} is no joint of the MJCF", closest(str(joint), joints))
            if joint in owner:
                raise SpecError(top.file, f"{key}[{i}]", f"joint {joint!r} is already in part {owner[joint]!r}",
                                "parts must be disjoint")
            owner[joint] = part
        parts[str(part)] = list(members)
    return parts


def _joint_values(fields: Fields, key: str, joints: list[str], inherit: dict, fallback,
                  sign: str | None = None) -> np.ndarray:
    """Per-joint values of ``key`` ([n]): YAML map over inherited/fallback values; ``sign``: 'positive', 'nonnegative'."""
    inherited = inherit.get("arrays", {}).get(key)
    base = np.array([inherited[j] for j in joints]) if inherited else fallback
    if not fields.has(key):
        if base is None:
            raise fields.error(key, "missing required key", "e.g. {'.*': 20.0}")
        values = np.asarray(base, dtype=np.float64)
    elif base is not None:
        over = resolve_joint_map(fields.data[key], joints, fields.file, fields.key(key), required=False)
        values = np.where(np.isnan(over), base, over)
    else:
        values = resolve_joint_map(fields.data[key], joints, fields.file, fields.key(key), required=True)
    if sign == "positive" and (values <= 0).any():
        j = joints[int(np.argmax(values <= 0))]
        raise fields.error(f"{key}.{j}", f"must be > 0, got {values[joints.index(j)]}", "give a positive value")
    if sign == "nonnegative" and (values < 0).any():
        j = joints[int(np.argmax(values < 0))]
        raise fields.error(f"{key}.{j}", f"must be ≥ 0, got {values[joints.index(j)]}", "give a non-negative value")
    return values


def _keyframe_pose(model: mujoco.MjModel, joints: list[str]) -> np.ndarray:
    """Joint positions of keyframe ``home`` if the MJCF has one, else ``qpos0``."""
    qpos = model.qpos0.copy()
    for k in range(model.nkey):
        if model.key(k).name == "home":
            qpos = model.key_qpos[k].copy()
    return np.array([qpos[model.jnt_qposadr[model.joint(j).id]] for j in joints])


def _actuator_effort(model: mujoco.MjModel, joints: list[str]) -> np.ndarray | None:
    """Torque limits from the actuators' ``forcerange`` or the joints' ``actuatorfrcrange``; None if absent."""
    out = []
    for j in joints:
        jid = model.joint(j).id
        limit = 0.0
        if model.jnt_actfrclimited[jid]:
            limit = float(np.max(np.abs(model.jnt_actfrcrange[jid])))
        for a in range(model.nu):
            if model.actuator_trnid[a, 0] == jid and model.actuator_forcelimited[a]:
                limit = float(np.max(np.abs(model.actuator_forcerange[a])))
        if limit <= 0:
            return None
        out.append(limit)
    return np.array(out)
