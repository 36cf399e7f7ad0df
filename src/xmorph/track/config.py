"""Tracker configuration: dataclasses built from a recipe's ``track:`` mapping (unknown keys are errors).

Layout (see ``docs/tracking.md`` and ``recipes/go2_locomotion.yaml``)::

    track:
      robot: go2
      references: {source: synthetic, held_out: 0.2, ...}
      env: {num_envs: 256, episode_s: 10, ...}
      prior: {schedule: linear, iterations: 300}
      observations: {policy: {term: params|null, ...}, privileged: {...}}
      rewards: {label: weight | {weight: w, term: name, <params>}, ...}
      terminations: {label: null | {term: name, <params>}, ...}
      randomisation: {friction: [lo, hi], ...}
      ppo: {...}
      student: {history: 1, beta_iterations: 50, ...}   # distillation of the deployable student (student.py)
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from xmorph.errors import SpecError, closest
from xmorph.plugins import loaded as loaded_plugins
from xmorph.spec.config import apply_mapping, checked_value
from xmorph.track import terms as T


@dataclass
class TermCfg:
    """One term: ``label`` (the YAML key), ``term`` (registered function), ``weight``, ``params``, ``noise``."""

    label: str
    term: str
    weight: float = 1.0
    params: dict[str, Any] = field(default_factory=dict)
    noise: float = 0.0


@dataclass
class ReferenceCfg:
    source: str = "synthetic"          # synthetic | synth (xmorph.motion.synth) | a folder of .npz clips
    kinds: list[str] = field(default_factory=lambda: ["walk", "trot", "turn"])
    clip_s: float = 12.0
    clips_per_kind: int = 3
    held_out: float = 0.2
    seed: int = 0
    behaviours: list[str] = field(default_factory=list)   # synth: behaviours to mix ([]: the robot's locomotion ones)
    minutes: float = 5.0               # synth: total reference time
    speed: list[float] = field(default_factory=lambda: [0.2, 0.7])   # synth: gait speeds, fraction of each gait's limit


# env.action_offset → what the policy's action offsets, as the student's layout.json names it (q_ref[t+1]: the next
# reference frame's joint positions, rad = default_pose + the ``ref_joint_pos`` observation's offset-1 slice)
ACTION_OFFSETS = {"default": "default_pose", "reference": "q_ref[t+1]"}


@dataclass
class EnvCfg:
    num_envs: int = 256
    episode_s: float = 10.0
    threads: int = 0                   # mujoco.batch threads (0: all CPUs)
    torch_threads: int = 1             # torch threads for the env's tensor ops (0: leave as is)
    action_clip: float = 10.0
    # what the policy's action offsets: "default" (q* = q0 + s·a, the paper's absolute joint targets) or
    # "reference" (q* = q̂_{t+1} + s·a, a residual on the next reference frame: a = 0 tracks the reference)
    action_offset: str = "default"
    observation_noise: bool = False    # Table 10 noise on the deployable group (students); teachers: off
    undesired_contact_bodies: list[str] = field(default_factory=list)   # regexes of body names
    contact_threshold: float = 1.0     # N
    init_noise: dict[str, float] = field(default_factory=lambda: {
        "root_pos": 0.02, "root_yaw": 0.1, "joint_pos": 0.05, "joint_vel": 0.1, "root_vel": 0.05})
    sampling: dict[str, float] = field(default_factory=lambda: {"bin_s": 1.0, "uniform_ratio": 0.1, "alpha": 0.01})
    reward_dt_scale: bool = True       # multiply rewards by the control dt (legged_gym / mjlab convention)
    kp: float | None = None            # override the spec's PD gains for tracking (None: the spec's)
    kd: float | None = None
    # override the MJCF's passive joint damping (N·m·s/rad) of the actuated joints (None: the MJCF's). The Go2's
    # Menagerie figure (2) suits its kp 100 servos; beside the authors' RL gains 20 / 0.5 it slows every joint
    joint_damping: float | None = None


@dataclass
class PriorCfg:
    """APEX decaying action prior λ: ``linear`` 1→0 over ``iterations``, ``exp`` γ^(it/k), ``cosine`` after ``hold``."""

    schedule: str = "linear"
    iterations: int = 300
    hold: int = 0
    gamma: float = 0.99
    k: float = 100.0
    start: float = 1.0


@dataclass
class PPOCfg:
    steps_per_env: int = 24
    iterations: int = 500
    epochs: int = 5
    minibatches: int = 4
    lr: float = 1e-3
    gamma: float = 0.99
    lmbda: float = 0.95
    clip_epsilon: float = 0.2
    entropy_coef: float = 0.005
    critic_coef: float = 1.0
    max_grad_norm: float = 1.0
    init_std: float = 1.0
    hidden: list[int] = field(default_factory=lambda: [512, 256, 128])
    collectors: int = 1                # >1: TorchRL multi-process collector, num_envs split between them
    start_method: str = "spawn"        # collector workers: spawn (TorchRL's default) | fork (Linux: starts in < 1 s,
                                       # re-imports nothing) | forkserver
    save_every: int = 50
    time_limit_s: float = 0.0          # stop after this wall time (0: none)
    threads: int = 0                   # torch threads for the whole run (0: leave as is; 1 on a small, shared CPU)
    seed: int = 1


@dataclass
class StudentCfg:
    """Deployable student distilled from the teacher (DAgger): ``xmorph train tracker --stage student``.

    The student reads the ``policy`` group (noised per term with ``observation_noise``) as a flattened history
    of its last ``history`` observations (1: the current one only; the paper uses 5 for B2-Z1). Rollouts mix
    teacher and student actions per step and world: the teacher's with probability β, linear
    ``beta_start`` → 0 over ``beta_iterations``; the loss is ‖π_student − π_teacher‖² on every visited state.
    """

    history: int = 1
    hidden: list[int] = field(default_factory=lambda: [512, 256, 128])
    iterations: int = 300
    steps_per_env: int = 24
    epochs: int = 2
    minibatches: int = 4
    lr: float = 5e-4
    max_grad_norm: float = 1.0
    beta_start: float = 1.0
    beta_iterations: int = 50
    buffer_iterations: int = 4          # DAgger aggregation: keep the visited states of this many iterations
    observation_noise: bool = True      # Table 10 noise on the student's inputs (the teacher's stay clean)
    prior: float = 0.0                  # APEX λ during distillation (deployment has none)
    save_every: int = 50
    time_limit_s: float = 0.0
    seed: int = 1


@dataclass
class TrackConfig:
    robot: str
    references: ReferenceCfg
    env: EnvCfg
    prior: PriorCfg
    observations: dict[str, list[TermCfg]]
    rewards: list[TermCfg]
    terminations: list[TermCfg]
    randomisation: dict[str, Any]
    ppo: PPOCfg
    file: str = ""
    student: StudentCfg = field(default_factory=StudentCfg)

    @classmethod
    def from_mapping(cls, mapping: dict, file: str = "<recipe>", key: str = "track") -> "TrackConfig":
        """The recipe loader's entry point (``xmorph.spec.recipe.STAGES``)."""
        return track_config(mapping, file)


TOP_KEYS = ("robot", "references", "env", "prior", "observations", "rewards", "terminations", "randomisation", "ppo",
            "student")
GROUPS = ("policy", "privileged")
SCHEDULES = ("linear", "exp", "cosine", "constant")
START_METHODS = ("spawn", "fork", "forkserver")
RANDOMISATION_KEYS = ("friction", "base_mass_offset", "base_mass_scale", "link_mass_scale", "com_offset", "kp_scale",
                      "kd_scale", "push_interval_s", "push_lin_vel", "push_ang_vel", "force_interval_s",
                      "external_force", "external_torque", "force_interval_s", "mount_offset", "mount_body")


def _terms(data: Any, table: dict, file: str, key: str, weighted: bool) -> list[TermCfg]:
    out = []
    if data is None:
        return out
    if not isinstance(data, dict):
        raise SpecError(file, key, f"expected a mapping of terms, got {data!r}", "write 'term_name: weight' lines")
    for label, value in data.items():
        where = f"{key}.{label}"
        params = {} if value is None else ({"weight": value} if isinstance(value, (int, float)) else value)
        if not isinstance(params, dict):
            raise SpecError(file, where, f"expected a weight or a mapping, got {value!r}", "e.g. 'joint_pos_imitation: 1.0'")
        params = dict(params)
        name = params.pop("term", label)
        if name not in table:
            raise SpecError(file, where, f"unknown term {name!r}", closest(str(name), sorted(table)))
        weight = checked_value(params.pop("weight", 1.0), 1.0, file, f"{where}.weight")
        noise = checked_value(params.pop("noise", 0.0), 0.0, file, f"{where}.noise")
        allowed = T.term_params(table[name])
        for p in params:
            if p not in allowed:
                raise SpecError(file, f"{where}.{p}", f"unknown parameter of {name!r}",
                                f"valid: {', '.join(allowed) or '(none)'}, plus "
                                + ("weight, term" if weighted else "noise, term"))
            if allowed[p] is not inspect.Parameter.empty:     # of its default's type (int → float allowed)
                params[p] = checked_value(params[p], allowed[p], file, f"{where}.{p}")
        sigma = params.get("sigma", 1.0)     # every term's sigma is a kernel or gate width it divides by
        if isinstance(sigma, bool) or not isinstance(sigma, (int, float)) or not sigma > 0:
            raise SpecError(file, f"{where}.sigma", f"must be a number > 0, got {sigma!r}", "e.g. sigma: 0.1")
        missing = [p for p, d in allowed.items() if d is inspect.Parameter.empty and p not in params]
        if missing:
            raise SpecError(file, where, f"missing parameter {missing[0]!r}", f"give {missing[0]}: <value>")
        if weighted and weight == 0.0:       # how an extending recipe drops a term it inherits
            continue
        out.append(TermCfg(label=str(label), term=name, weight=weight, params=params, noise=noise))
    return out


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def track_config(data: dict, file: str = "<recipe>", overrides: dict | None = None) -> TrackConfig:
    """Build a :class:`TrackConfig` from the ``track:`` mapping (``overrides`` merged on top)."""
    if not isinstance(data, dict):
        raise SpecError(file, "track", f"expected a mapping, got {data!r}", "see docs/tracking.md")
    for k in data:
        if k not in TOP_KEYS:
            raise SpecError(file, f"track.{k}", "unknown key", closest(str(k), list(TOP_KEYS)))
    if overrides:
        data = _merge(data, overrides)
    if "robot" not in data:
        raise SpecError(file, "track.robot", "missing required key", "name the robot, e.g. robot: go2")
    obs = data.get("observations") or {}
    for g in obs:
        if g not in GROUPS:
            raise SpecError(file, f"track.observations.{g}", "unknown observation group", closest(str(g), list(GROUPS)))
    prior = apply_mapping(PriorCfg(), data.get("prior"), file, "track.prior")
    if prior.schedule not in SCHEDULES:
        raise SpecError(file, "track.prior.schedule", f"unknown schedule {prior.schedule!r}",
                        closest(prior.schedule, list(SCHEDULES)))
    rand = data.get("randomisation") or {}
    for k in rand:
        if k not in RANDOMISATION_KEYS:
            raise SpecError(file, f"track.randomisation.{k}", "unknown key", closest(str(k), list(RANDOMISATION_KEYS)))
    cfg = TrackConfig(
        robot=str(data["robot"]),
        references=apply_mapping(ReferenceCfg(), data.get("references"), file, "track.references"),
        env=apply_mapping(EnvCfg(), data.get("env"), file, "track.env"),
        prior=prior,
        observations={g: _terms(obs.get(g), T.OBSERVATIONS, file, f"track.observations.{g}", False) for g in GROUPS},
        rewards=_terms(data.get("rewards"), T.REWARDS, file, "track.rewards", True),
        terminations=_terms(data.get("terminations"), T.TERMINATIONS, file, "track.terminations", False),
        randomisation=dict(rand),
        ppo=apply_mapping(PPOCfg(), data.get("ppo"), file, "track.ppo"),
        file=file,
        student=apply_mapping(StudentCfg(), data.get("student"), file, "track.student"),
    )
    # the plug-ins imported when it was built (xmorph.plugins): TrackingEnv re-imports them in spawned workers
    # and from checkpoints. An attribute, not a field: pickled with the config, not part of the stage hash.
    cfg.plugins = loaded_plugins()
    if cfg.ppo.start_method not in START_METHODS:
        raise SpecError(file, "track.ppo.start_method", f"unknown start method {cfg.ppo.start_method!r}",
                        closest(cfg.ppo.start_method, list(START_METHODS)))
    if cfg.env.action_offset not in ACTION_OFFSETS:
        raise SpecError(file, "track.env.action_offset", f"unknown action offset {cfg.env.action_offset!r}",
                        f"one of {', '.join(ACTION_OFFSETS)}")
    if cfg.env.joint_damping is not None and cfg.env.joint_damping < 0:
        raise SpecError(file, "track.env.joint_damping", f"must be ≥ 0 N·m·s/rad, got {cfg.env.joint_damping!r}",
                        "leave it out to keep the MJCF's damping")
    if cfg.student.history < 1:
        raise SpecError(file, "track.student.history", f"history {cfg.student.history} < 1",
                        "1 = the current observation only")
    if not cfg.observations["policy"]:
        raise SpecError(file, "track.observations.policy", "no deployable observation terms",
                        "list at least one, e.g. projected_gravity: null")
    return cfg


def load_track_config(recipe: str | Path, profile: str | None = None, overrides: dict | None = None) -> TrackConfig:
    """The ``track:`` config of ``recipe`` (a path or a recipe name; ``extends`` and ``profile`` applied)."""
    from xmorph.spec.recipe import load_recipe

    loaded = load_recipe(recipe, profile, validate=False)
    if "track" not in loaded.sections:
        raise SpecError(str(loaded.file), "track", "missing the 'track:' section", "see docs/tracking.md")
    return track_config(loaded.sections["track"], str(loaded.file), overrides)


def prior_scale(cfg: PriorCfg, iteration: int, steps_per_env: int = 24) -> float:
    """λ at PPO ``iteration`` (APEX: 1 → 0). ``exp`` counts env steps as DecAP: γ^(it·steps/k)."""
    import math

    it = max(0, iteration - cfg.hold)
    if iteration < cfg.hold:
        return cfg.start
    if cfg.schedule == "constant":
        return cfg.start
    if cfg.schedule == "linear":
        return cfg.start * max(0.0, 1.0 - it / max(1, cfg.iterations))
    if cfg.schedule == "exp":
        return cfg.start * cfg.gamma ** (it * steps_per_env / cfg.k)
    return cfg.start * (0.5 * (1 + math.cos(math.pi * min(1.0, it / max(1, cfg.iterations)))))
