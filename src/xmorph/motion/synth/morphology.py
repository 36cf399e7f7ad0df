"""What the synthesizer needs to know about a robot, derived from its spec alone (no robot-specific code).

* Contacts: the spec's feet grouped by limb (feet moved by exactly the same joints form one contact, e.g.
  the G1's toe + heel; the group's common body is added as a third point so the sole stays flat).
* Layout: each contact's side (left/right, from its default-pose y) and row (front to back, from x).
* Manipulators: end-effectors that are no foot, moved by joints of their own (G1 hands, B2-Z1 gripper);
  for a robot without such, the end-effectors that are feet (Go2 paws, Yuna front tips).
* Reach: stance height of every foot point (its height above the floor in the default standing pose),
  leg length, and the empirically reachable stride / lateral step / body height (batched IK tests).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import torch

from xmorph.errors import XMorphError
from xmorph.motion.synth.ik import solve_ik
from xmorph.motion.synth.kinematics import DTYPE, TreeKinematics

REACH_TOL = 2e-3  # m: a target counts as reached within this error


@dataclass
class Contact:
    """One ground contact: its points (feet, plus the common body for multi-point feet)."""

    name: str
    points: list[str]            # names of the target points (kin order indices in ``index``)
    index: list[int]             # indices into Morphology.points
    feet: list[int]              # indices (into Morphology.points) of the real foot points (measured)
    joints: list[int]            # joints that move it exclusively
    default: np.ndarray          # [k, 3] base-frame positions of its points at the default pose (root at nominal)
    side: int = 0                # 0 left, 1 right
    row: int = 0                 # 0 front
    leg_length: float = 0.0      # m
    manipulator: bool = False    # may be lifted as an arm (when the robot has no other manipulator)


@dataclass
class Manipulator:
    name: str                    # end-effector name
    point: int                   # index into Morphology.points
    joints: list[int]
    contact: int | None          # index of the contact it is, if a foot
    side: int
    root: np.ndarray             # [3] base-frame position of the limb's first joint (default pose)
    default: np.ndarray          # [3] base-frame position of the point (default pose, root at nominal)
    length: float                # m, chain length from the limb root to the point


@dataclass
class Morphology:
    spec: object
    points: list[str]
    kin: TreeKinematics
    contacts: list[Contact]
    manipulators: list[Manipulator]
    stance_height: np.ndarray    # [P] world z of every point in the default standing pose
    rows: int
    reach: dict = field(default_factory=dict)   # stride_x, step_y, height_min, height_max (m)

    @property
    def leg_length(self) -> float:
        return float(np.mean([c.leg_length for c in self.contacts])) if self.contacts else 0.0


def _default_points(kin: TreeKinematics, spec) -> np.ndarray:
    q = torch.tensor(spec.default_pose, dtype=DTYPE)[None]
    root = torch.tensor([[0.0, 0.0, spec.nominal_base_height]], dtype=DTYPE)
    return kin.forward(q, root, torch.eye(3, dtype=DTYPE)[None])[0].numpy()


def _chain_length(spec, joints: list[int], point_pos: np.ndarray, joint_pos: np.ndarray) -> float:
    pts = [joint_pos[j] for j in joints] + [point_pos]
    return float(sum(np.linalg.norm(b - a) for a, b in zip(pts[:-1], pts[1:])))


@lru_cache(maxsize=16)
def _analyse(spec) -> Morphology:
    model = spec.robot_model
    feet = list(spec.feet)
    probe = TreeKinematics(spec, feet + [p for p in spec.end_effectors.values() if p not in feet])
    mask = probe.mask.numpy()
    # group feet by identical joint sets
    groups: dict[tuple, list[str]] = {}
    for i, f in enumerate(feet):
        groups.setdefault(tuple(np.nonzero(mask[i])[0]), []).append(f)
    points: list[str] = []
    contacts: list[Contact] = []
    site_body = {model.site(s).name: int(model.site_bodyid[s]) for s in range(model.nsite)}
    for members in groups.values():
        names = list(members)
        if len(members) >= 2:
            bodies = {site_body.get(m) for m in members}
            if len(bodies) == 1 and None not in bodies:
                names.append(model.body(bodies.pop()).name)
        start = len(points)
        points += names
        contacts.append(Contact(name="", points=names, index=list(range(start, start + len(names))),
                                feet=list(range(start, start + len(members))), joints=[], default=np.zeros(0)))
    ee_points = [p for p in spec.end_effectors.values() if p not in points]
    points += [p for p in dict.fromkeys(ee_points)]
    kin = TreeKinematics(spec, points)
    kmask = kin.mask.numpy()
    default = _default_points(kin, spec)
    # joint origins at the default pose (for leg lengths / limb roots)
    jkin = TreeKinematics(spec, [model.body(model.jnt_bodyid[model.joint(j).id]).name for j in spec.joint_names])
    joint_pos = _default_points(jkin, spec)
    part_of = {spec.joint_names.index(j): p for p, js in spec.parts.items() for j in js}
    for c in contacts:
        own = [j for j in np.nonzero(kmask[c.index[0]])[0]]
        c.joints = [int(j) for j in own]
        c.default = default[c.index]
        parts = [part_of[j] for j in c.joints if j in part_of]
        c.name = max(set(parts), key=parts.count) if parts else points[c.index[0]]
        centre = c.default[: len(c.feet)].mean(0)
        c.leg_length = _chain_length(spec, c.joints, centre, joint_pos) if c.joints else 0.0
    # side and row
    if contacts:
        ys = np.array([c.default[: len(c.feet)].mean(0)[1] for c in contacts])
        for c, y in zip(contacts, ys):
            c.side = 0 if y >= 0 else 1
        for side in (0, 1):
            members = sorted([c for c in contacts if c.side == side], key=lambda c: -c.default[:, 0].mean())
            for r, c in enumerate(members):
                c.row = r
    rows = max((c.row for c in contacts), default=-1) + 1
    # manipulators
    point_index = {p: i for i, p in enumerate(points)}
    manipulators: list[Manipulator] = []
    contact_of_point = {points[c.feet[0]]: k for k, c in enumerate(contacts) if len(c.feet) == 1}
    candidates = [(ee, p) for ee, p in spec.end_effectors.items() if p not in spec.feet]
    for ee, p in candidates:
        i = point_index[p]
        others = np.ones(len(points), bool)
        others[i] = False
        others &= np.array([points[k] != p for k in range(len(points))])
        shared = kmask[others].any(0)
        own = [int(j) for j in np.nonzero(kmask[i] & ~shared)[0]]
        if own:
            manipulators.append(_manipulator(ee, i, own, None, default, joint_pos))
    if not manipulators:
        for ee, p in spec.end_effectors.items():
            if p in contact_of_point:
                k = contact_of_point[p]
                contacts[k].manipulator = True
                manipulators.append(_manipulator(ee, point_index[p], contacts[k].joints, k, default, joint_pos))
    stance = default[:, 2].copy()
    morph = Morphology(spec=spec, points=points, kin=kin, contacts=contacts, manipulators=manipulators,
                       stance_height=stance, rows=rows)
    if contacts and not spec.fixed_base:
        morph.reach = _reach(morph)
    return morph


def _manipulator(ee, i, joints, contact, default, joint_pos) -> Manipulator:
    root = joint_pos[joints[0]]
    length = float(sum(np.linalg.norm(b - a) for a, b in zip(
        [joint_pos[j] for j in joints] + [], [joint_pos[j] for j in joints[1:]] + [default[i]])))
    side = 0 if default[i][1] >= 0 else 1
    return Manipulator(name=ee, point=i, joints=joints, contact=contact, side=side, root=root,
                       default=default[i].copy(), length=length)


def analyse(spec) -> Morphology:
    """The (cached) morphology of ``spec``."""
    old = torch.get_num_threads()
    torch.set_num_threads(1)   # small tensors: one intra-op thread is much faster (and steady under load)
    try:
        return _analyse(spec)
    finally:
        torch.set_num_threads(old)


def _reach(morph: Morphology) -> dict:
    """Empirical reach: the largest foot displacements (all contacts at once) that IK still reaches."""
    spec = morph.spec
    nominal = spec.nominal_base_height
    L = max(morph.leg_length, 1e-3)
    idx = [i for c in morph.contacts for i in c.index]
    foot_default = torch.tensor(np.concatenate([c.default for c in morph.contacts]), dtype=DTYPE)
    steps = np.linspace(0.0, 1.0, 26)[1:] * L
    cases = []
    for axis, sign in ((0, 1), (0, -1), (1, 1), (1, -1)):
        for s in steps:
            d = np.zeros(3)
            d[axis] = sign * s
            cases.append(("xy", axis, sign, s, d, 0.0))
    for s in np.linspace(-0.8, 0.5, 53):
        cases.append(("z", 2, 1, s * nominal, np.zeros(3), s * nominal))
    b = len(cases)
    targets = torch.zeros(b, len(morph.points), 3, dtype=DTYPE)
    weights = torch.zeros(b, len(morph.points), dtype=DTYPE)
    root = torch.zeros(b, 3, dtype=DTYPE)
    for k, (_, _, _, _, d, dz) in enumerate(cases):
        targets[k, idx] = foot_default + torch.tensor(d, dtype=DTYPE)
        weights[k, idx] = 1.0
        root[k, 2] = nominal + dz
    q_ref = torch.tensor(spec.default_pose, dtype=DTYPE).expand(b, -1).clone()
    res = solve_ik(morph.kin, root, torch.eye(3, dtype=DTYPE).expand(b, 3, 3), targets, weights, q_ref,
                   torch.tensor(spec.joint_limits, dtype=DTYPE), iterations=60, tol=1e-5)
    ok = (res.error.max(-1).values < REACH_TOL).numpy()

    def limit(filter_fn) -> float:
        best = 0.0
        for k, case in enumerate(cases):
            if filter_fn(case):
                if not ok[k]:
                    break
                best = case[3]
        return best

    fx = min(limit(lambda c: c[0] == "xy" and c[1] == 0 and c[2] == 1),
             limit(lambda c: c[0] == "xy" and c[1] == 0 and c[2] == -1))
    fy = min(limit(lambda c: c[0] == "xy" and c[1] == 1 and c[2] == 1),
             limit(lambda c: c[0] == "xy" and c[1] == 1 and c[2] == -1))
    zs = np.array([c[3] for c in cases if c[0] == "z"])
    zok = np.array([ok[k] for k, c in enumerate(cases) if c[0] == "z"])
    centre = int(np.argmin(np.abs(zs)))
    lo = hi = centre
    while lo > 0 and zok[lo - 1]:
        lo -= 1
    while hi < len(zs) - 1 and zok[hi + 1]:
        hi += 1
    if not zok[centre]:
        raise XMorphError(f"{spec.name}: the default pose does not reach its own feet — check default_pose and "
                          "nominal_base_height in the spec")
    return {"foot_x": 0.8 * fx, "foot_y": 0.8 * fy, "height_min": 0.9 * float(zs[lo]),
            "height_max": 0.9 * float(zs[hi]), "leg_length": L, "swing_height": 0.15 * L,
            "period": _period(L)}


def _period(leg_length: float) -> float:
    """A natural gait cycle (s) from the leg length (pendulum scaling)."""
    return 2.6 * math.sqrt(leg_length / 9.81)
