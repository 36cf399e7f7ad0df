"""The behaviour registry: plain functions ``(morph, params, rng) → (segments, label)`` registered by name.

Add one with the :func:`behaviour` decorator (see ``docs/motion-library.md``). Parameters are declared with
defaults (``None`` = chosen from the robot's reach, or at random by seed where noted); unknown behaviour or
parameter names raise an error listing the valid ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import mujoco
import numpy as np

from xmorph.errors import XMorphError, closest
from xmorph.motion.synth.gaits import GAITS, get_gait, valid_gaits
from xmorph.motion.synth.plan import LimbTask, Segment, max_speed


@dataclass
class Behaviour:
    name: str
    build: Callable
    params: dict[str, tuple[object, str]]
    description: str
    requires: Callable | None = None      # morph → reason it cannot run, or None
    tags: tuple[str, ...] = field(default_factory=tuple)

    def available(self, morph) -> str | None:
        return self.requires(morph) if self.requires else None


BEHAVIOURS: dict[str, Behaviour] = {}
COMMON = {"seconds": (None, "clip length (s)")}


def behaviour(name: str, description: str, params: dict | None = None, requires=None, tags=()):
    def wrap(fn):
        BEHAVIOURS[name] = Behaviour(name, fn, {**COMMON, **(params or {})}, description, requires, tuple(tags))
        return fn
    return wrap


def get_behaviour(name: str) -> Behaviour:
    if name not in BEHAVIOURS:
        raise XMorphError(f"unknown behaviour {name!r} — {closest(name, sorted(BEHAVIOURS), n=40)}")
    return BEHAVIOURS[name]


def resolve_params(b: Behaviour, params: dict) -> dict:
    unknown = [k for k in params if k not in b.params]
    if unknown:
        raise XMorphError(f"behaviour {b.name!r} has no parameter {unknown[0]!r} — "
                          f"{closest(unknown[0], list(b.params), n=20)}")
    out = {k: d for k, (d, _) in b.params.items()}
    for k, v in params.items():
        default = b.params[k][0]
        if isinstance(v, str) and not isinstance(default, str):
            try:
                v = float(v)
            except ValueError:
                if default is not None:
                    raise XMorphError(f"parameter {k}={v!r} of {b.name!r} is not a number") from None
        out[k] = v
    return out


# ------------------------------------------------------------------ helpers
def default_gait(morph) -> str:
    gaits = valid_gaits(morph)
    for g in ("tripod", "trot", "walk"):
        if g in gaits and (g != "tripod" or morph.rows >= 3) and (g != "trot" or morph.rows == 2):
            return g
    return gaits[0]


def _needs_legs(morph):
    return None if morph.contacts else "it has no feet"


def _needs_lateral(morph):
    if not morph.contacts:
        return "it has no feet"
    return None if morph.reach["foot_y"] >= 1e-3 else "its legs cannot step sideways (no lateral reach)"


def _needs_manip(morph):
    return None if morph.manipulators else "its spec names no end-effector that can act as a manipulator"


def _needs_arm(morph):
    if any(m.contact is None for m in morph.manipulators):
        return None
    return "it has no manipulator besides its feet"


def _needs_pair(morph):
    feet = [m for m in morph.manipulators if m.contact is not None]
    if len(feet) >= 2 and len(morph.contacts) - 2 >= 4:
        return None
    return "it needs two foot-limbs and at least four other legs to stand on"


def _pick_limb(morph, limb, rng, kinds=("arm", "foot")):
    pool = [m for m in morph.manipulators if ("arm" if m.contact is None else "foot") in kinds]
    if not pool:
        raise XMorphError(f"robot {morph.spec.name!r} has no limb that can act as a manipulator")
    if limb is None or limb == "auto":
        return pool[int(rng.integers(len(pool)))] if len(pool) > 1 else pool[0]
    for m in pool:
        if m.name == limb:
            return m
    raise XMorphError(f"unknown limb {limb!r} for robot {morph.spec.name!r} — {closest(str(limb), [m.name for m in pool])}")


def _limb_word(m) -> str:
    side = "" if abs(m.default[1]) < 0.02 else ("left " if m.side == 0 else "right ")
    return f"{side}{'arm' if m.contact is None else 'front leg'}"


def _com_xy(spec) -> np.ndarray:
    model = spec.robot_model
    data = mujoco.MjData(model)
    qpos = model.qpos0.copy()
    for j, v in zip(spec.joint_names, spec.default_pose):
        qpos[model.jnt_qposadr[model.joint(j).id]] = v
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    root = model.body(spec.root_body).id
    # express in the root frame (root position/orientation as in qpos)
    rel = data.subtree_com[root] - data.xpos[root]
    return (data.xmat[root].reshape(3, 3).T @ rel)[:2]


def support_shift(morph, lifted: list) -> tuple[float, float]:
    """Body (dx, dy) moving the centre of mass over the support polygon of the contacts not lifted."""
    rest = [c for k, c in enumerate(morph.contacts) if k not in lifted]
    centre = np.mean([c.default[: len(c.feet), :2].mean(0) for c in rest], axis=0)
    shift = 0.85 * (centre - _com_xy(morph.spec))
    fx, fy = morph.reach["foot_x"], morph.reach["foot_y"]
    return float(np.clip(shift[0], -0.8 * fx, 0.8 * fx)), float(np.clip(shift[1], -0.8 * fy, 0.8 * fy))


def _seconds(p, default):
    return float(p["seconds"]) if p["seconds"] is not None else default


def reachable(morph, m, points: np.ndarray) -> np.ndarray:
    """[k] bool: manipulator ``m`` reaches each point [k, 3] (default standing frame) from the default pose."""
    import torch

    from xmorph.motion.synth.ik import solve_ik
    from xmorph.motion.synth.kinematics import DTYPE

    spec = morph.spec
    k = len(points)
    targets = torch.zeros(k, len(morph.points), 3, dtype=DTYPE)
    weights = torch.zeros(k, len(morph.points), dtype=DTYPE)
    for c in morph.contacts:
        targets[:, c.index] = torch.tensor(c.default, dtype=DTYPE)
        weights[:, c.index] = 1.0
    targets[:, m.point] = torch.tensor(points, dtype=DTYPE)
    weights[:, m.point] = 1.0
    root = torch.tensor([0.0, 0.0, spec.nominal_base_height], dtype=DTYPE).expand(k, 3)
    q_ref = torch.tensor(spec.default_pose, dtype=DTYPE).expand(k, -1).clone()
    old = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        res = solve_ik(morph.kin, root, torch.eye(3, dtype=DTYPE).expand(k, 3, 3), targets, weights, q_ref,
                       torch.tensor(spec.joint_limits, dtype=DTYPE), iterations=40)
    finally:
        torch.set_num_threads(old)
    return (res.error.max(-1).values < 3e-3).numpy()


def _goal_offset(m, direction, reach: float, morph=None, spread: np.ndarray | None = None) -> tuple[float, float, float]:
    """Offset from the default point to ``root + reach·length·direction``; with ``morph``, pulled back along the
    line from the default point until the limb reaches it (and ``goal ± spread`` too)."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    goal = m.root + reach * m.length * d
    if morph is not None:
        fractions = np.linspace(1.0, 0.1, 19)
        cands = m.default[None] + fractions[:, None] * (goal - m.default)[None]
        tests = [cands] + ([cands + spread[None], cands - spread[None]] if spread is not None else [])
        ok = np.all([reachable(morph, m, c) for c in tests], axis=0)
        f = 0.92 * fractions[int(np.argmax(ok))] if ok.any() else 0.0   # with a margin
        goal = m.default + f * (goal - m.default)
    return tuple(float(v) for v in goal - m.default)


def _mirror(m, vec):
    x, y, z = vec
    return (x, y if m.side == 0 else -y, z)


# ------------------------------------------------------------------ standing behaviours
@behaviour("stand", "stand still in the default pose", requires=_needs_legs, tags=("stand",))
def _stand(morph, p, rng):
    return [Segment(_seconds(p, 4.0))], "stand still"


@behaviour("squat", "lower the body and rise again (squat / body lowering)",
           {"depth": (0.8, "fraction of the reachable lowering"), "cycles": (2.0, "number of squats")},
           requires=_needs_legs, tags=("stand",))
def _squat(morph, p, rng):
    total = _seconds(p, 6.0)
    cycles = max(1, int(p["cycles"]))
    dz = float(p["depth"]) * morph.reach["height_min"]
    segs = [Segment(0.4)]
    each = (total - 0.8) / cycles
    for _ in range(cycles):
        segs += [Segment(each / 2, dz=dz), Segment(each / 2)]
    segs.append(Segment(0.4))
    return segs, f"squat down {abs(dz) * 100:.0f} cm and stand up, {cycles} times"


@behaviour("sway", "sway the body from side to side and roll with it",
           {"amplitude": (0.5, "fraction of the lateral reach"), "frequency": (0.5, "Hz")},
           requires=_needs_legs, tags=("stand",))
def _sway(morph, p, rng):
    amp = float(p["amplitude"]) * max(morph.reach["foot_y"], 0.3 * morph.reach["foot_x"])
    sway = {"dy": amp, "roll": -0.6 * amp / max(morph.leg_length, 1e-3), "frequency": float(p["frequency"]),
            "dx": 0.3 * amp if morph.reach["foot_y"] < 1e-3 else 0.0}
    if morph.reach["foot_y"] < 1e-3:
        sway["dy"], sway["roll"], sway["dx"] = 0.0, 0.0, amp
    return [Segment(_seconds(p, 6.0), sway=sway)], f"sway the body from side to side at {p['frequency']:g} Hz"


@behaviour("tilt", "tilt the body: roll left and right, pitch down and up",
           {"roll": (0.2, "rad"), "pitch": (0.2, "rad")}, requires=_needs_legs, tags=("stand",))
def _tilt(morph, p, rng):
    total = _seconds(p, 6.0)
    r, q = float(p["roll"]), float(p["pitch"])
    e = total / 6
    segs = [Segment(e), Segment(e, roll=r), Segment(e, roll=-r), Segment(e, pitch=q), Segment(e, pitch=-q), Segment(e)]
    return segs, f"tilt the body: roll ±{r:.2f} rad, pitch ±{q:.2f} rad"


# ------------------------------------------------------------------ locomotion
def _gait_label(gait, vx, vy, wz):
    parts = []
    if abs(vx) > 1e-6:
        parts.append(f"{'forward' if vx > 0 else 'backward'} at {abs(vx):.2f} m/s")
    if abs(vy) > 1e-6:
        parts.append(f"sideways {'left' if vy > 0 else 'right'} at {abs(vy):.2f} m/s")
    if abs(wz) > 1e-6:
        parts.append(f"turning {'left' if wz > 0 else 'right'} at {abs(wz):.2f} rad/s")
    return f"{gait} " + (" ".join(parts) if parts else "in place")


def _locomotion(gait_name):
    def build(morph, p, rng):
        get_gait(gait_name, morph)
        total = _seconds(p, 8.0)
        vx = p["speed"] if p["speed"] is not None else 0.6 * max_speed(morph, gait_name, 0)
        vy, wz = float(p["lateral"]), float(p["yaw_rate"])
        turn = float(p["turn"])
        h = float(p["height"])
        kw = {"dz": h}
        if p["swing_height"] is not None:
            kw["swing_height"] = float(p["swing_height"])
        if p["period"] is not None:
            kw["period"] = float(p["period"])
        move = total - 1.2
        if turn:
            segs = [Segment(0.5, dz=h), Segment(move / 2, gait_name, vx=vx, vy=vy, yaw_rate=wz, **kw),
                    Segment(move / 2, gait_name, vx=0.5 * vx, yaw_rate=turn, **kw), Segment(0.7, dz=h)]
            label = f"{_gait_label(gait_name, vx, vy, wz)} then turn {'left' if turn > 0 else 'right'}"
        else:
            segs = [Segment(0.5, dz=h), Segment(move, gait_name, vx=vx, vy=vy, yaw_rate=wz, **kw), Segment(0.7, dz=h)]
            label = _gait_label(gait_name, vx, vy, wz)
        return segs, label
    return build


LOCO_PARAMS = {"speed": (None, "forward speed m/s (default 0.6 × the gait's limit)"), "lateral": (0.0, "m/s"),
               "yaw_rate": (0.0, "rad/s"), "turn": (0.0, "yaw rate (rad/s) of a second, turning half (0: none)"),
               "height": (0.0, "body height offset (m)"), "swing_height": (None, "m"), "period": (None, "gait cycle (s)")}


def _gait_requires(name):
    def check(morph):
        if not morph.contacts:
            return "it has no feet"
        return None if name in valid_gaits(morph) else f"gait {name!r} needs {GAITS[name].min_rows} rows of legs"
    return check


for _name, _g in GAITS.items():
    behaviour(_name, f"locomotion with the {_name} gait ({_g.description})", LOCO_PARAMS,
              requires=_gait_requires(_name), tags=("gait",))(_locomotion(_name))


def _gait_param(morph, p):
    return str(p["gait"]) if p["gait"] not in (None, "auto") else default_gait(morph)


@behaviour("turn_in_place", "turn on the spot", {"yaw_rate": (None, "rad/s (default 0.6 × limit)"),
                                                "gait": ("auto", "gait name")}, requires=_needs_lateral, tags=("transition",))
def _turn(morph, p, rng):
    g = _gait_param(morph, p)
    wz = p["yaw_rate"] if p["yaw_rate"] is not None else min(1.0, 0.6 * max_speed(morph, g, 2))
    total = _seconds(p, 6.0)
    return [Segment(0.5), Segment(total - 1.2, g, yaw_rate=wz), Segment(0.7)], \
        f"turn in place to the {'left' if wz > 0 else 'right'} at {abs(wz):.2f} rad/s ({g})"


@behaviour("side_step", "step sideways", {"speed": (None, "m/s, + left (default 0.6 × limit)"),
                                          "gait": ("auto", "gait name")}, requires=_needs_lateral, tags=("transition",))
def _side(morph, p, rng):
    g = _gait_param(morph, p)
    vy = p["speed"] if p["speed"] is not None else 0.6 * max_speed(morph, g, 1) * (1 if rng.random() < 0.5 else -1)
    total = _seconds(p, 6.0)
    return [Segment(0.5), Segment(total - 1.2, g, vy=vy), Segment(0.7)], \
        f"side-step to the {'left' if vy > 0 else 'right'} at {abs(vy):.2f} m/s ({g})"


@behaviour("start_stop", "start walking, stop, start again, stop", {"speed": (None, "m/s"), "gait": ("auto", "gait")},
           requires=_needs_legs, tags=("transition",))
def _start_stop(morph, p, rng):
    g = _gait_param(morph, p)
    vx = p["speed"] if p["speed"] is not None else 0.6 * max_speed(morph, g, 0)
    total = _seconds(p, 10.0)
    e = total / 5
    return [Segment(e), Segment(e, g, vx=vx), Segment(e), Segment(e, g, vx=vx), Segment(e)], \
        f"start, {g} forward at {vx:.2f} m/s, stop, start again and stop"


# ------------------------------------------------------------------ limbs
def _lift_schedule(morph, m, task, total, label):
    if m.contact is None:
        return [Segment(0.3), Segment(total - 0.6, limbs=[task]), Segment(0.3)], label
    dx, dy = support_shift(morph, [m.contact])
    dz = 0.3 * morph.reach["height_min"]
    shift = 1.0
    hold = total - 2 * shift - 0.4
    return [Segment(0.2), Segment(shift, dx=dx, dy=dy, dz=dz),
            Segment(hold, dx=dx, dy=dy, dz=dz, limbs=[task]), Segment(shift), Segment(0.2)], \
        label + f" while standing on {len(morph.contacts) - 1} legs"


@behaviour("raise_limb", "raise a manipulator limb (an arm overhead, or a front leg forward-up on the other legs)",
           {"limb": ("auto", "end-effector name (auto: by seed)"),
            "reach": (None, "fraction of the limb length (default 0.8 arm, 0.6 leg)")},
           requires=_needs_manip, tags=("limb",))
def _raise(morph, p, rng):
    m = _pick_limb(morph, p["limb"], rng)
    total = _seconds(p, 5.0)
    d = (0.15, 0.15, 1.0) if m.contact is None else (1.0, 0.1, -0.15)
    r = float(p["reach"]) if p["reach"] is not None else (0.8 if m.contact is None else 0.6)
    task = LimbTask(m.name, "raise", _goal_offset(m, _mirror(m, d), r, morph))
    return _lift_schedule(morph, m, task, total, f"raise the {_limb_word(m)}")


@behaviour("wave_limb", "raise a limb and wave it", {"limb": ("auto", "end-effector name"), "frequency": (1.2, "Hz"),
                                                    "amplitude": (0.25, "fraction of the limb length")},
           requires=_needs_manip, tags=("limb",))
def _wave(morph, p, rng):
    m = _pick_limb(morph, p["limb"], rng)
    total = _seconds(p, 6.0)
    d = (0.3, 0.6, 0.75) if m.contact is None else (1.0, 0.2, 0.0)
    r = 0.75 if m.contact is None else 0.55
    amp = float(p["amplitude"]) * m.length * (1.0 if m.contact is None else 0.4)
    axis = _mirror(m, (0.0, 1.0, 0.0) if m.contact is None else (0.0, 0.6, 0.8))
    task = LimbTask(m.name, "wave", _goal_offset(m, _mirror(m, d), r, morph, amp * np.asarray(axis)), amplitude=amp,
                    frequency=float(p["frequency"]), axis=axis)
    return _lift_schedule(morph, m, task, total, f"wave the {_limb_word(m)}")


def _random_reach(m, rng, morph=None) -> tuple[float, float, float]:
    az = rng.uniform(-0.6, 0.9)
    el = rng.uniform(-0.4, 0.6)
    d = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
    hi = 0.85 if m.contact is None else 0.6
    return _goal_offset(m, _mirror(m, d), rng.uniform(0.45, hi), morph)


@behaviour("reach", "reach end-effector targets (random by seed unless x, y, z are given, m from the default point)",
           {"limb": ("auto", "end-effector name"), "count": (2.0, "number of targets"), "x": (None, "m"),
            "y": (None, "m"), "z": (None, "m")}, requires=_needs_manip, tags=("limb",))
def _reach(morph, p, rng):
    m = _pick_limb(morph, p["limb"], rng)
    total = _seconds(p, 6.0)
    n = max(1, int(p["count"]))
    if p["x"] is not None or p["y"] is not None or p["z"] is not None:
        goals = [tuple(float(p[k] or 0.0) for k in ("x", "y", "z"))] * n
    else:
        goals = [_random_reach(m, rng, morph) for _ in range(n)]
    if m.contact is None:
        each = (total - 0.6) / n
        segs = [Segment(0.3)] + [Segment(each, limbs=[LimbTask(m.name, "reach", g)]) for g in goals] + [Segment(0.3)]
        return segs, f"reach {n} target(s) with the {_limb_word(m)}"
    segs, label = _lift_schedule(morph, m, LimbTask(m.name, "reach", goals[0]), total, f"reach with the {_limb_word(m)}")
    return segs, label


@behaviour("walk_reach", "walk while reaching with an arm (not a leg)",
           {"limb": ("auto", "end-effector name"), "speed": (None, "m/s"), "gait": ("auto", "gait")},
           requires=_needs_arm, tags=("limb", "gait"))
def _walk_reach(morph, p, rng):
    m = _pick_limb(morph, p["limb"], rng, kinds=("arm",))
    g = _gait_param(morph, p)
    vx = p["speed"] if p["speed"] is not None else 0.5 * max_speed(morph, g, 0)
    total = _seconds(p, 8.0)
    goal = _random_reach(m, rng, morph)
    task = LimbTask(m.name, "reach", goal, ramp=1.0)
    return [Segment(0.5), Segment(total - 1.2, g, vx=vx, limbs=[task]), Segment(0.7)], \
        f"{g} forward at {vx:.2f} m/s while reaching with the {_limb_word(m)}"


@behaviour("raise_front_limbs", "raise both front foot-limbs as arms and stand on the other legs",
           {"reach": (0.7, "fraction of the limb length"), "wave": (0.0, "wave amplitude (fraction of the limb)")},
           requires=_needs_pair, tags=("limb",))
def _raise_pair(morph, p, rng):
    pair = [m for m in morph.manipulators if m.contact is not None][:2]
    total = _seconds(p, 6.0)
    dx, dy = support_shift(morph, [m.contact for m in pair])
    dz = 0.3 * morph.reach["height_min"]
    mode = "wave" if float(p["wave"]) else "raise"
    tasks = [LimbTask(m.name, mode, _goal_offset(m, _mirror(m, (0.8, 0.2, 0.6)), float(p["reach"]), morph,
                                                 np.array([0.0, 0.0, float(p["wave"]) * m.length])),
                      amplitude=float(p["wave"]) * m.length, frequency=1.0, axis=(0.0, 0.0, 1.0)) for m in pair]
    hold = total - 2.4
    return [Segment(0.2), Segment(1.0, dx=dx, dy=dy, dz=dz), Segment(hold, dx=dx, dy=dy, dz=dz, limbs=tasks),
            Segment(1.0), Segment(0.2)], \
        f"raise both front legs as arms and {'wave them' if mode == 'wave' else 'hold them up'} on " \
        f"{len(morph.contacts) - 2} legs"
