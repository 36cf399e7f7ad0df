"""The recipe's ``downstream:`` section: the task scene, the limb, success, the reference and the prior variants.

Layout (see ``docs/downstream.md`` and ``recipes/yuna_door.yaml``)::

    downstream:
      scene:
        object: door                       # door (hinged, on a placed frame) | box (free body on the floor)
        pos: {x: [0.60, 0.66], y: [-0.04, 0.04]}   # placement ranges (m, world), drawn per world at every reset
        door: {width: 0.5, height: 0.45, ...}      # sizes of the object kind (DoorCfg / BoxCfg)
      limb: FR_tip                         # end-effector (spec name) that should touch the object
      success: 0.3                         # door angle (rad) / box push along +x (m) that counts as done
      hold_s: 0.5                          # ... held that long with the limb on the object (0: reached once)
      reference: {behaviour: reach, seconds: 4.0, params: {limb: FR_tip, x: 0.3, z: 0.1}}   # or {clips: DIR}
      # or the X-Morph chain: a G1 behaviour (or G1 clips) → retarget → correct, when the task starts:
      # reference: {behaviour: reach, params: {limb: right_hand, x: 0.35, z: -0.15}, retarget: RUN, correct: RUN}
      # (the chain's corrected clips are re-stepped when the recipe's restep: section is enabled, as the
      # pipeline's correct stage does)
      priors:
        action: {schedule: linear, iterations: 40}          # APEX λ (track.prior) for --prior action
        shaping: {iterations: 40, rewards: {ee_pos_imitation: {weight: 2.0, sigma: 0.1}}}
        warmstart: {tracker: null, iterations: 40}          # null: train a tracker of the reference first
      train: {iterations: 80, seeds: 3}
      eval: {worlds: 32}

The task's own observation / reward / termination terms (:mod:`xmorph.downstream.terms`) are listed in the
recipe's ``track:`` section next to the tracker's.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from xmorph.correct.restep import RestepConfig
from xmorph.downstream import PRIORS
from xmorph.downstream import terms as _terms  # noqa: F401  (the task terms the track: section lists)
from xmorph.errors import SpecError, closest
from xmorph.spec.config import apply_mapping, checked_value

OBJECTS = ("door", "box")


@dataclass
class DoorCfg:
    """A door leaf hinged on a vertical axis at its left edge (+y); closed, it faces the robot (−x)."""

    width: float = 0.5          # m, along y from the hinge
    height: float = 0.45        # m
    thickness: float = 0.02     # m
    bottom: float = 0.02        # m above the floor
    mass: float = 1.0           # kg
    damping: float = 0.3        # N·m·s/rad at the hinge
    friction: float = 0.05      # N·m hinge friction loss (a door that does not drift open)
    stiffness: float = 0.0      # N·m/rad hinge spring toward closed: > 0, a kicked door swings shut again
    handle_height: float = 0.08  # m above the floor: where the limb should push (a handle plate)
    handle_from_edge: float = 0.1  # m from the free edge


@dataclass
class BoxCfg:
    size: list[float] = field(default_factory=lambda: [0.12, 0.2, 0.1])   # m, full extents x, y, z
    mass: float = 0.5           # kg
    friction: float = 0.6       # sliding, box–floor and box–robot


@dataclass
class SceneCfg:
    object: str = "door"
    pos: dict[str, list[float]] = field(default_factory=lambda: {"x": [0.6, 0.6], "y": [0.0, 0.0]})
    door: DoorCfg = field(default_factory=DoorCfg)
    box: BoxCfg = field(default_factory=BoxCfg)


@dataclass
class ReferenceCfg:
    """The prior's robot reference: a synthesized behaviour (``xmorph.motion.synth``) or a folder of clips —
    robot clips as they are, or, with ``retarget`` set, *source* (G1) clips sent through the X-Morph chain
    (retarget → correct) when the task starts; the behaviour is then synthesized on the source robot."""

    behaviour: str = "reach"
    seconds: float = 4.0
    params: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    clips: str = ""             # a folder of .npz clips (e.g. the pipeline's corrected output): used instead
    retarget: str = ""          # a retargeter run (``xmorph train retarget`` / ``xmorph run``): the chain's first stage
    correct: str = ""           # a corrector run for its output (optional; needs ``retarget``)


@dataclass
class ShapingCfg:
    iterations: int = 40        # tracking-reward weights fade linearly 1 → 0 over these PPO iterations
    rewards: dict[str, Any] = field(default_factory=lambda: {"joint_pos_imitation": {"weight": 1.0, "sigma": 0.3}})


@dataclass
class WarmstartCfg:
    tracker: str = ""           # a tracker run (checkpoint.pt) of this recipe's observations; "": train one
    iterations: int = 40        # PPO iterations of that tracker (tracking rewards only, no task terms)


@dataclass
class PriorsCfg:
    action: dict[str, Any] = field(default_factory=lambda: {"schedule": "linear", "iterations": 40})
    shaping: ShapingCfg = field(default_factory=ShapingCfg)
    warmstart: WarmstartCfg = field(default_factory=WarmstartCfg)


@dataclass
class TrainCfg:
    iterations: int = 80
    seeds: int = 3


@dataclass
class EvalCfg:
    worlds: int = 32            # one episode per world, from the first frame, λ = 0, the policy's mean action


@dataclass
class DownstreamCfg:
    scene: SceneCfg
    limb: str
    success: float
    reference: ReferenceCfg
    priors: PriorsCfg
    train: TrainCfg
    eval: EvalCfg
    hold_s: float = 0.0         # s the goal must be held with the limb on the object (0: reached once, touched once)
    file: str = ""
    restep: RestepConfig = field(default_factory=RestepConfig)  # the recipe's restep: section (load_downstream)

    @classmethod
    def from_mapping(cls, mapping: dict, file: str = "<recipe>", key: str = "downstream") -> "DownstreamCfg":
        """The recipe loader's entry point (``xmorph.spec.recipe.STAGES``)."""
        return downstream_config(mapping, file)


TOP_KEYS = ("scene", "limb", "success", "hold_s", "reference", "priors", "train", "eval")


def downstream_config(data: dict, file: str = "<recipe>") -> DownstreamCfg:
    """Build a :class:`DownstreamCfg` from the ``downstream:`` mapping (unknown keys are errors)."""
    if not isinstance(data, dict):
        raise SpecError(file, "downstream", f"expected a mapping, got {data!r}", "see docs/downstream.md")
    for k in data:
        if k not in TOP_KEYS:
            raise SpecError(file, f"downstream.{k}", "unknown key", closest(str(k), list(TOP_KEYS)))
    for k in ("limb", "success"):
        if k not in data:
            raise SpecError(file, f"downstream.{k}", "missing required key",
                            "limb: the end-effector that touches the object; success: the door angle (rad) / push (m)")
    scene = apply_mapping(SceneCfg(), data.get("scene"), file, "downstream.scene")
    if scene.object not in OBJECTS:
        raise SpecError(file, "downstream.scene.object", f"unknown object {scene.object!r}", closest(scene.object, list(OBJECTS)))
    scene.pos = _ranges(scene.pos, file, "downstream.scene.pos")
    raw_priors = dict(data.get("priors") or {})
    bad = [k for k in raw_priors if k not in PRIORS[1:]]
    if bad:
        raise SpecError(file, f"downstream.priors.{bad[0]}", "unknown prior", closest(str(bad[0]), list(PRIORS[1:])))
    priors = PriorsCfg(
        action=dict(raw_priors.get("action") or PriorsCfg().action),
        shaping=apply_mapping(ShapingCfg(), raw_priors.get("shaping"), file, "downstream.priors.shaping"),
        warmstart=apply_mapping(WarmstartCfg(), raw_priors.get("warmstart"), file, "downstream.priors.warmstart"))
    cfg = DownstreamCfg(scene=scene, limb=str(data["limb"]),
                        success=checked_value(data["success"], 0.0, file, "downstream.success"),
                        reference=apply_mapping(ReferenceCfg(), data.get("reference"), file, "downstream.reference"),
                        priors=priors, train=apply_mapping(TrainCfg(), data.get("train"), file, "downstream.train"),
                        eval=apply_mapping(EvalCfg(), data.get("eval"), file, "downstream.eval"),
                        hold_s=checked_value(data.get("hold_s", 0.0), 0.0, file, "downstream.hold_s"), file=file)
    if cfg.success <= 0:
        raise SpecError(file, "downstream.success", f"must be > 0, got {cfg.success}", "e.g. 0.3 (rad) for a door")
    if cfg.hold_s < 0:
        raise SpecError(file, "downstream.hold_s", f"must be ≥ 0, got {cfg.hold_s}", "e.g. 0.5 (s); 0: reached once")
    if cfg.reference.correct and not cfg.reference.retarget:
        raise SpecError(file, "downstream.reference.correct", "a corrector needs the retargeter it corrects",
                        "set downstream.reference.retarget: RUN too")
    return cfg


def _ranges(pos: Any, file: str, key: str) -> dict[str, list[float]]:
    if not isinstance(pos, dict):
        raise SpecError(file, key, f"expected {{x: [lo, hi], y: [lo, hi]}}, got {pos!r}")
    out = {}
    for ax, r in pos.items():
        if ax not in ("x", "y"):
            raise SpecError(file, f"{key}.{ax}", "unknown axis", "x or y (m, world)")
        if not (isinstance(r, (list, tuple)) and len(r) == 2 and float(r[0]) <= float(r[1])):
            raise SpecError(file, f"{key}.{ax}", f"expected [lo, hi] with lo ≤ hi, got {r!r}", "e.g. [0.6, 0.66]")
        out[ax] = [float(r[0]), float(r[1])]
    return {"x": out.get("x", [0.0, 0.0]), "y": out.get("y", [0.0, 0.0])}


def load_downstream(recipe, profile: str | None = None):
    """(the recipe's :class:`DownstreamCfg`, its loaded :class:`~xmorph.spec.recipe.Recipe`)."""
    from xmorph.spec.recipe import load_recipe

    loaded = load_recipe(recipe, profile, validate=False)
    if "downstream" not in loaded.sections:
        raise SpecError(str(loaded.file), "downstream", "missing the 'downstream:' section",
                        "see docs/downstream.md (e.g. recipes/yuna_door.yaml)")
    cfg = downstream_config(loaded.sections["downstream"], str(loaded.file))
    cfg.restep = loaded.config("restep")
    if cfg.restep.enabled and not cfg.reference.correct:
        raise SpecError(str(loaded.file), "restep.enabled", "re-stepping applies to the X-Morph chain's corrected "
                        "references, and this task has none", "set downstream.reference.retarget and "
                        "downstream.reference.correct, or restep: {enabled: false}")
    return cfg, loaded
