"""Corrector configuration: dataclasses whose defaults are the paper's Appendix C (network) and Table 9
(loss weights); the authors' released code uses other weights, kept as the ``authors`` preset.

A recipe's ``correct:`` section maps onto :class:`CorrectConfig` (sections ``model``, ``loss``,
``contact``, ``train`` and ``profiles``) through :meth:`CorrectConfig.from_mapping`; an unknown key is a
:class:`~xmorph.errors.SpecError` naming the file, the key and the valid keys. See ``docs/corrector.md``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any

from xmorph.errors import SpecError
from xmorph.spec.config import apply_mapping


@dataclass
class ModelConfig:
    """Temporal residual network (paper Appendix C; bounds from the authors' corrector.yaml)."""

    num_blocks: int = 6          # residual 1-D conv blocks, dilation 2^(i mod 3)
    hidden: int = 192
    kernel_size: int = 5
    dropout: float = 0.1
    joint_delta_max: float = 1.0      # rad, bound of the joint residual (tanh × bound)
    root_pos_delta_max: float = 1.0   # m, bound of the root-position residual
    yaw_delta_max: float = 0.25       # rad, bound of the heading residual
    correct_root_xy: bool = True      # False freezes that root channel to the input
    correct_root_z: bool = True
    correct_yaw: bool = True


@dataclass
class LossConfig:
    """Loss weights λ (paper Table 9)."""

    preserve_joints: float = 10.0
    preserve_root_vel_xy: float = 0.5
    preserve_root_vel_z: float = 1.0
    preserve_yaw_rate: float = 0.5
    smooth_residual: float = 0.05
    smooth_joint_vel: float = 0.05
    smooth_joint_acc: float = 0.05
    skating: float = 1.0
    # not in Table 9: foot speed weighted by the output's own (differentiable) nearness to the ground — a
    # moving foot must stop or lift; Table 1's foot slip counts every near-ground foot (docs/corrector.md)
    scuffing: float = 0.0
    grounding: float = 25.0
    # not in Table 9: shortfall² of a moving foot under contact.swing_height (m²) — swings reach a step height
    # instead of skimming the floor; the Go2 trackers trained on such references still did not step
    # (docs/corrector.md, "Step height")
    clearance: float = 0.0
    # not in Table 9: |h| of the lowest foot per frame — some foot is always down (no hovering)
    support: float = 0.0
    # not in Table 9: on still frames, the centre of mass lies inside the support polygon of the feet down, and
    # those feet touch the floor (m²; contact.balance_*) — a standing robot that lifts a paw shifts its weight
    balance: float = 0.0
    joint_limits: float = 0.01
    # "input": the joint-acceleration term is mean(Δ²q²) of the output over that of the input (dimensionless,
    # 1 for an unchanged clip, the same at any fps); "frame": Table 9 literally, (rad/frame²)² — at 30 fps
    # 1/900² of the SI value, so λ = 0.05 is ~1e-5 of the other terms and does nothing (docs/corrector.md)
    joint_acc_norm: str = "input"


JOINT_ACC_NORMS = ("input", "frame")
CONTACT_REFERENCES = ("floor", "lowest_foot")


# The authors' configs/models/corrector.yaml (commit 051dd214): no joint vel/acc terms (nor xmorph's scuffing /
# support / balance), other weights.
AUTHORS_LOSS = dict(preserve_joints=10.0, preserve_root_vel_xy=0.1, preserve_root_vel_z=0.75, preserve_yaw_rate=0.5,
                    smooth_residual=0.5, smooth_joint_vel=0.0, smooth_joint_acc=0.0, skating=2.5, grounding=25.0,
                    joint_limits=0.01, scuffing=0.0, support=0.0, clearance=0.0, balance=0.0)


@dataclass
class ContactConfig:
    """The soft contact rule c = exp(−(max(h, 0)/ground_margin)²) · exp(−(u/contact_speed)²), smoothed.

    h is the height of a foot's contact surface above the ground (m; the foot point minus its resting
    height, e.g. the foot-sphere radius), u its horizontal speed (m/s). Contact is estimated on the
    corrector's *input* and is not differentiated through.
    """

    ground_margin: float = 0.025      # m, σ of the height factor (authors' corrector)
    contact_speed: float = 1.0        # m/s, σ of the speed factor (0 = height only, as the authors)
    ground_height: float = 0.0        # m, z of the floor
    swing_height: float = 0.05        # m, the step height the clearance term asks of a moving foot
    swing_speed: float = 0.3          # m/s, tanh scale of "moving" in the clearance term
    smooth_passes: int = 1            # passes of the [0.25, 0.5, 0.25] temporal filter
    source_gate: bool = True          # gate skating/grounding by the source clip's contact when one is given
    # also ground the corrected clip's *own* slow, low feet (the same rule on the output, no gradient): a foot
    # the corrector slowed down must land, not hover (not in the paper)
    own_contact: bool = False
    # how many feet the ``support`` loss keeps on the ground in every frame (the lowest ones, whichever they are):
    # 1 lets a walk balance on one foot with the others hovering (docs/corrector.md, "Hovering")
    support_feet: int = 1
    # the input's contact measured from the floor ("floor") or from its lowest foot in each frame
    # ("lowest_foot"): a raw clip whose base sits too low or too high still has stance feet — the ones level
    # with its lowest — and those are the feet skating stops and grounding puts on the floor
    contact_reference: str = "floor"
    # the ``balance`` term: frames whose *input* root moves slower than balance_speed (m/s) and turns slower than
    # balance_yaw_rate (rad/s) count as still; a foot within balance_down (m) of the floor is down; the centre of
    # mass keeps balance_margin (m) inside their polygon
    balance_speed: float = 0.1
    balance_yaw_rate: float = 0.3
    balance_down: float = 0.03
    balance_margin: float = 0.02


@dataclass
class TrainConfig:
    """Optimisation (authors' corrector.yaml: whole clips, batch 4, 100 epochs, AdamW 3e-4 / 1e-5, cosine)."""

    batch_size: int = 4
    epochs: int = 100
    lr: float = 3e-4
    weight_decay: float = 1e-5
    grad_clip: float = 1.0
    val_fraction: float = 0.1
    max_frames: int = 0           # 0 = whole clips; else clips longer than this are cut into pieces
    time_budget_s: float = 0.0    # 0 = none; else stop after this many seconds (the last epoch finishes)
    seed: int = 42
    threads: int = 0              # torch intra-op threads; 0 = torch's default
    device: str = "auto"
    log_every: int = 1            # epochs between progress lines
    wandb: str = "off"            # off | offline | online


SECTIONS = {"model": ModelConfig, "loss": LossConfig, "contact": ContactConfig, "train": TrainConfig}

# Profiles overlay the sections. "quick" was sized on the 2-core CPU (docs/corrector.md).
PROFILES: dict[str, dict[str, dict[str, Any]]] = {
    "full": {},
    "quick": {"train": dict(epochs=30, max_frames=240, time_budget_s=270.0), "model": dict(hidden=96)},
    "authors": {"loss": AUTHORS_LOSS},
}


@dataclass
class CorrectConfig:
    model: ModelConfig = field(default_factory=ModelConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    train: TrainConfig = field(default_factory=TrainConfig)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "CorrectConfig":
        """Inverse of :meth:`to_dict` (checkpoints); keys unknown to this version are dropped."""
        out = cls()
        for name, kind in SECTIONS.items():
            valid = {f.name for f in fields(kind)}
            setattr(out, name, kind(**{k: v for k, v in (data.get(name) or {}).items() if k in valid}))
        return out

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any] | None, file: str = "<recipe>", key: str = "correct", *,
                     profile: str | None = None, overrides: dict[str, Any] | None = None) -> "CorrectConfig":
        """A config from a recipe's ``correct:`` mapping.

        Precedence (lowest first): dataclass defaults, the built-in ``profile``, the mapping's sections,
        the mapping's ``profiles.<profile>``, then ``overrides`` ({"train.epochs": 2, ...}).
        """
        data = dict(mapping or {})
        if not isinstance(mapping or {}, dict):
            raise SpecError(file, key, f"expected a mapping, got {mapping!r}")
        valid_top = [*SECTIONS, "profiles"]
        for name in data:
            if name not in valid_top:
                raise SpecError(file, f"{key}.{name}", "unknown key", f"valid: {', '.join(valid_top)}")
        own = data.get("profiles") or {}
        if not isinstance(own, dict):
            raise SpecError(file, f"{key}.profiles", f"expected a mapping, got {own!r}")
        if profile is not None and profile not in PROFILES and profile not in own:
            raise SpecError(file, f"{key}.profiles", f"unknown profile {profile!r}",
                            f"valid: {', '.join(sorted(set(PROFILES) | set(own)))}")
        for name, layer in own.items():
            _check_layer(layer, file, f"{key}.profiles.{name}")
        cfg = cls()
        layers = [(PROFILES.get(profile or "", {}), f"{key}"), ({k: data[k] for k in SECTIONS if k in data}, key),
                  (own.get(profile or "", {}) or {}, f"{key}.profiles.{profile}")]
        for layer, where in layers:
            _check_layer(layer, file, where)
            for section, values in layer.items():
                setattr(cfg, section, apply_mapping(getattr(cfg, section), values, file, f"{where}.{section}"))
        for dotted, value in (overrides or {}).items():
            section, _, name = dotted.partition(".")
            if section not in SECTIONS:
                raise SpecError(file, dotted, "unknown section", f"valid: {', '.join(SECTIONS)}")
            setattr(cfg, section, apply_mapping(getattr(cfg, section), {name: value}, file, f"{key}.{section}"))
        _check_non_negative(cfg, file, key)
        if cfg.contact.support_feet < 1:
            raise SpecError(file, f"{key}.contact.support_feet", f"must be ≥ 1, got {cfg.contact.support_feet!r}",
                            "the number of lowest feet the support term keeps on the ground (1 = some foot)")
        if cfg.contact.contact_reference not in CONTACT_REFERENCES:
            raise SpecError(file, f"{key}.contact.contact_reference", f"unknown value {cfg.contact.contact_reference!r}",
                            f"valid: {', '.join(CONTACT_REFERENCES)}")
        if cfg.loss.joint_acc_norm not in JOINT_ACC_NORMS:
            raise SpecError(file, f"{key}.loss.joint_acc_norm", f"unknown value {cfg.loss.joint_acc_norm!r}",
                            f"valid: {', '.join(JOINT_ACC_NORMS)}")
        return cfg


def _check_layer(layer, file: str, where: str) -> None:
    if not isinstance(layer, dict):
        raise SpecError(file, where, f"expected a mapping, got {layer!r}")
    for section, values in layer.items():
        if section not in SECTIONS:
            raise SpecError(file, f"{where}.{section}", "unknown key", f"valid: {', '.join(SECTIONS)}")
        if not isinstance(values, dict):
            raise SpecError(file, f"{where}.{section}", f"expected a mapping, got {values!r}")


def _check_non_negative(cfg: "CorrectConfig", file: str, key: str) -> None:
    """Every number of the corrector's config (weights, sizes, thresholds) is ≥ 0."""
    for section in SECTIONS:
        for f in fields(getattr(cfg, section)):
            value = getattr(getattr(cfg, section), f.name)
            if isinstance(value, (int, float)) and not isinstance(value, bool) and value < 0:
                raise SpecError(file, f"{key}.{section}.{f.name}", f"must be ≥ 0, got {value!r}")
