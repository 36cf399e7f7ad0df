"""Retargeter configuration: dataclasses whose defaults are the paper's Tables 6 and 8.

A recipe's ``retarget:`` section maps onto :class:`RetargetConfig` (sections ``model``, ``loss``,
``train`` and ``profiles``); an unknown key is a :class:`~xmorph.errors.SpecError` naming the file,
the key and the valid keys. Loss weights default per task (Table 6 columns; the two tasks the
table has no column for take the authors' released settings, see ``docs/retargeter.md``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from xmorph.errors import SpecError, closest
from xmorph.spec.config import apply_mapping


@dataclass
class ModelConfig:
    """Network sizes (Table 8 and the authors' config defaults)."""

    token_dim: int = 32            # transformer token width d
    num_layers: int = 1            # transformer layers
    num_heads: int = 1
    ff_dim: int = 256              # transformer feed-forward width
    dropout: float = 0.0
    conv_layers: int = 2           # temporal convs (encoder) = deconvs (decoder), each stride 2
    kernel_size: int = 15
    latent_dim: int = 32           # channels per shared body part in the latent sequence
    skeleton_dim: int = 32         # morphology embedding e^r per shared part
    dis_hidden: int = 256
    dis_layers: int = 3
    dis_kernel_size: int = 15
    root_height: bool = False      # not in the paper: a root-height channel (m) in both robots' features, so the
    #                                retargeted body can crouch with the human (loss.retar_height maps it)


@dataclass
class LossConfig:
    """Loss weights (λ) and matching settings; defaults = Table 6, Go2 locomotion column."""

    rec: float = 2.5
    adv: float = 1.0
    cycle_latent: float = 0.1
    cycle_fk: float = 0.1
    cycle_motion: float = 50.0
    retar_vel: float = 250.0
    retar_yaw: float = 25.0
    retar_height: float = 250.0    # with model.root_height: z_dst/z_nom,dst = z_src/z_nom,src (losses.retarget_height_loss)
    yaw_rate_scale: float = 1.0
    joint_limits: float = 0.1
    joint_limit_threshold: float = 0.85   # penalty outside this central fraction of each joint range
    skating: float = 1.0
    grounding: float = 10.0
    scuffing: float = 0.0     # not in Table 6: near-ground foot speed, differentiated (xmorph.motion.contact_terms)
    support: float = 0.0      # not in Table 6: |h| of the lowest target foot while the source has a foot down
    ee: float = 0.0
    ee_direction: float = 0.0  # not in Table 6: 1 − cosine of the target EE path vs the source's (scale-free)
    gait_sync: float = 0.0     # not in Table 6: the target's feet step in time with the source's (losses.gait_sync_loss)
    swing: float = 0.0         # not in Table 6: the target's feet swing as far as the source's (× swing_scale)
    swing_scale: float = 0.0   # target/source leg-swing amplitude; 0 = the speed mapping's vmax ratio
    ground_margin: float = 0.025          # σ of the soft contact rule (m)
    contact_gate: str = "per_foot"        # per_foot: each target foot by its own height/speed; source: the paper's
    contact_speed: float = 0.1            # u_c of the per-foot planted weight (m/s), as the Table-1 contact rule
    vel_deadzone: float = 0.075           # m/s, speed below which the velocity mapping is the identity
    src_vmax_percentile: float = 82.5     # speed percentile that maps source speed onto target speed
    dst_vmax_percentile: float = 99.0
    ee_ref_frames: int = 5                # EE displacement is taken from the mean of these first frames
    extra: dict = field(default_factory=dict)  # user loss terms {name: weight} (xmorph.retarget.losses.retarget_loss)


# Table 6 (Go2 loco, Yuna loco, Yuna L+M, B2-Z1 L+M) and the authors' released runs for the other two.
TASK_LOSS_DEFAULTS: dict[str, dict[str, float]] = {
    "go2_locomotion": {},
    "yuna_locomotion": dict(cycle_latent=0.5, cycle_motion=10.0, yaw_rate_scale=0.5, grounding=5.0,
                            ground_margin=0.05, vel_deadzone=0.05, src_vmax_percentile=90.0),
    "yuna_locomanip": dict(cycle_latent=0.5, cycle_fk=0.25, cycle_motion=10.0, skating=5.0, grounding=5.0,
                           ee=0.5, ground_margin=0.05, vel_deadzone=0.05, src_vmax_percentile=90.0),
    "b2_z1_locomanip": dict(cycle_latent=0.5, cycle_fk=0.25, cycle_motion=10.0, retar_yaw=20.0, yaw_rate_scale=0.5,
                            joint_limits=0.01, skating=0.1, grounding=5.0, ee=0.5, ground_margin=0.05,
                            src_vmax_percentile=95.0, dst_vmax_percentile=90.0),
    # not in Table 6: teacher_loco_g1_b2_z1 run and the manipulation/g1_to_go2 pair of the authors' code
    "b2_z1_locomotion": dict(cycle_latent=1.0, cycle_motion=10.0, retar_yaw=20.0, yaw_rate_scale=0.5, skating=0.25,
                             grounding=5.0, ground_margin=0.05, src_vmax_percentile=95.0, dst_vmax_percentile=90.0),
    "go2_locomanip": dict(cycle_latent=1.0, cycle_motion=10.0, yaw_rate_scale=0.75, skating=1.0, grounding=5.0,
                          ee=0.25, src_vmax_percentile=95.0, dst_vmax_percentile=90.0),
}


@dataclass
class TrainConfig:
    """Optimisation and data settings (Table 8; windows of 64 frames, stride 20)."""

    batch_size: int = 128
    lr_g: float = 1e-4
    lr_d: float = 1e-4
    window: int = 64
    stride: int = 20
    steps: int = 300_000          # generator steps (≈ 3001 epochs of the authors' data)
    time_budget_s: float = 0.0    # 0 = none; else stop after this many seconds of training (validated, saved)
    val_fraction: float = 0.1
    val_every: int = 500          # steps between validations ("epochs" of the CLI's progress)
    ckpt_every: int = 500
    log_every: int = 50
    disc_every: int = 1           # discriminator updates once every this many generator steps
    grad_clip: float = 0.0        # 0 = off
    seed: int = 0
    yaw_norm: str = "shared"      # shared: yaw-rate channel mean 0, one std for both robots; per_robot: own stats
    threads: int = 0              # torch intra-op threads; 0 = torch's default
    device: str = "auto"
    wandb: str = "off"            # off | offline | online


@dataclass
class RetargetConfig:
    model: ModelConfig = field(default_factory=ModelConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    train: TrainConfig = field(default_factory=TrainConfig)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any] | None, file: str = "<recipe>", key: str = "retarget") -> "RetargetConfig":
        """The recipe loader's entry point (``xmorph.spec.recipe.STAGES``); see :func:`build_config`."""
        return build_config(mapping, file=file)


# Profiles overlay the train/model sections. "quick" was sized by profiling on the 2-core CPU
# (docs/retargeter.md): batch 32 × 32 frames is ≈ 0.5–0.6 s wall per step (1 thread, shared machine).
PROFILES: dict[str, dict[str, dict[str, Any]]] = {
    "full": {},
    "quick": {"train": dict(batch_size=32, window=32, stride=16, steps=1200, lr_g=3e-4, lr_d=3e-4, val_every=250,
                            ckpt_every=250, log_every=25),
              "model": dict(dis_hidden=64)},
}

# Profiles also scale the task's loss weights (applied before any recipe value, which still wins). With 1000
# steps the physics terms, tiny next to the cycle and velocity terms, do not get the legs stepping: the Go2
# floats its feet ~4 cm and slides (foot slip ≈ 1.2 m/s at 500 steps of the paper's weights).
PROFILE_LOSS_GAINS: dict[str, dict[str, float]] = {
    "full": {},
    "quick": {"grounding": 10.0, "skating": 5.0, "joint_limits": 100.0},
}

# How the physics terms pick the target feet they act on (docs/retargeter.md, "Contact gating"):
# per_foot — each target foot by its own height and speed; source — the paper's rule (any source contact
# grounds every target foot).
CONTACT_GATES = ("per_foot", "source")

SECTIONS = {"model": ModelConfig, "loss": LossConfig, "train": TrainConfig}


def build_config(data: dict[str, Any] | None = None, *, task: str = "", profile: str = "full",
                 file: str = "<recipe>", overrides: dict[str, Any] | None = None) -> RetargetConfig:
    """A :class:`RetargetConfig` from a recipe's ``retarget:`` mapping.

    Precedence (lowest first): dataclass defaults, the task's Table-6 loss weights (times the profile's
    :data:`PROFILE_LOSS_GAINS`), the profile,
    the mapping's ``model``/``loss``/``train`` sections, the mapping's ``profiles.<profile>`` section,
    then ``overrides`` ({"train.steps": 10, ...}). Unknown keys raise :class:`SpecError`.
    """
    data = dict(data or {})
    for key in data:
        if key not in (*SECTIONS, "profiles"):
            raise SpecError(file, f"retarget.{key}", "unknown key", closest(str(key), [*SECTIONS, "profiles"]))
    if profile not in PROFILES and profile not in (data.get("profiles") or {}):
        raise SpecError(file, "retarget.profiles", f"unknown profile {profile!r}",
                        f"valid: {', '.join(sorted(set(PROFILES) | set(data.get('profiles') or {})))}")
    cfg = RetargetConfig()
    cfg.loss = apply_mapping(cfg.loss, TASK_LOSS_DEFAULTS.get(task, {}), file, "retarget.loss")
    for name, gain in PROFILE_LOSS_GAINS.get(profile, {}).items():
        setattr(cfg.loss, name, getattr(cfg.loss, name) * gain)
    layers = [PROFILES.get(profile, {}), {k: data[k] for k in SECTIONS if k in data},
              ((data.get("profiles") or {}).get(profile) or {})]
    for layer in layers:
        if not isinstance(layer, dict):
            raise SpecError(file, "retarget", f"expected a mapping, got {layer!r}")
        for section, values in layer.items():
            if section not in SECTIONS:
                raise SpecError(file, f"retarget.{section}", "unknown section", closest(section, list(SECTIONS)))
            if not isinstance(values, dict):
                raise SpecError(file, f"retarget.{section}", f"expected a mapping, got {values!r}")
            setattr(cfg, section, apply_mapping(getattr(cfg, section), values, file, f"retarget.{section}"))
    for dotted, value in (overrides or {}).items():
        section, _, key = dotted.partition(".")
        if section not in SECTIONS:
            raise SpecError(file, dotted, "unknown section", closest(section, list(SECTIONS)))
        setattr(cfg, section, apply_mapping(getattr(cfg, section), {key: value}, file, section))
    _check_extra_losses(cfg.loss.extra, file)
    if cfg.loss.contact_gate not in CONTACT_GATES:
        raise SpecError(file, "retarget.loss.contact_gate", f"unknown value {cfg.loss.contact_gate!r}",
                        f"valid: {', '.join(CONTACT_GATES)}")
    if cfg.loss.swing_scale < 0:
        raise SpecError(file, "retarget.loss.swing_scale", f"must be ≥ 0, got {cfg.loss.swing_scale}",
                        "use the target/source leg-swing amplitude ratio, or 0 for the speed mapping's vmax ratio")
    if cfg.train.time_budget_s < 0:
        raise SpecError(file, "retarget.train.time_budget_s", f"must be ≥ 0, got {cfg.train.time_budget_s}",
                        "give the seconds of training to allow, or 0 for no limit")
    return cfg


def _check_extra_losses(extra: dict, file: str) -> None:
    """Every ``retarget.loss.extra`` name must be a registered term (plug-in) and its weight a number."""
    from xmorph.retarget.losses import EXTRA_LOSSES

    for name, weight in extra.items():
        where = f"retarget.loss.extra.{name}"
        if name not in EXTRA_LOSSES:
            known = sorted(EXTRA_LOSSES)
            raise SpecError(file, where, "unknown loss term", (closest(str(name), known) + "; " if known else "")
                            + "register it with @xmorph.retarget.losses.retarget_loss in a plugin listed under "
                            "the recipe's plugins:")
        if isinstance(weight, bool) or not isinstance(weight, (int, float)):
            raise SpecError(file, where, f"expected a weight (a number), got {weight!r}", f"e.g. {name}: 1.0")


def config_from_dict(data: dict[str, Any]) -> RetargetConfig:
    """Inverse of :meth:`RetargetConfig.to_dict` (used by checkpoints)."""
    return RetargetConfig(**{name: kind(**data.get(name, {})) for name, kind in SECTIONS.items()})
