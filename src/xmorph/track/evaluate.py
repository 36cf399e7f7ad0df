"""Tracking evaluation in MuJoCo (paper Table 2): run a tracker on reference clips, measure what it executed.

One world per clip, started at the clip's first frame with no start noise, the APEX prior off (λ = 0), run
to the clip's end or until a termination term fires (a *fall*). With ``randomise`` the recipe's domain
randomisation is on and the student sees its observation noise; off, both are off. The executed root and
joint trajectory (one frame per control step; frame t pairs with reference frame t) is scored by
:func:`xmorph.metrics.tracking.tracking_metrics` against the reference at the control rate, over the frames
it survived. Pooled values are frame-weighted over clips (RMSEs: root of the frame-weighted mean square).
``window_s`` > 0 cuts every clip into consecutive windows of that length (a last, shorter window is kept if it
is at least half as long), each its own episode (``clip@start_s``): long clips become the issue's "10 s
episodes", and a fall ends only its window. ``ignore_terminations`` names termination terms that end no
episode here: ``root_drift`` as in the live sim2sim (:mod:`xmorph.interfaces.teleop`, the paper's Table 2
protocol), so a tracker that falls behind its reference is scored over the whole clip instead of leaving it.
These settings, with the seed and the seconds left unscored, are an :class:`EvalProtocol`.

Policies: a student run (``--stage student``) or a teacher run; both checkpoints hold the config they were
trained with (older teacher checkpoints only their recipe's path: give ``recipe`` and ``profile``). A teacher
runs on any clips: its privileged ``motion_id`` is a per-clip descriptor.
"""

from __future__ import annotations

import copy
import logging
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import torch

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip

TABLE2 = ("joint_mae", "root_vel_rmse", "yaw_rate_rmse", "base_height_std", "foot_slip")
TABLE2_NAMES = {"joint_mae": "Joint MAE", "root_vel_rmse": "Root vel. RMSE", "yaw_rate_rmse": "Yaw-rate RMSE",
                "base_height_std": "Base height std.", "foot_slip": "Foot slip mean"}
RMSE_KEYS = ("root_vel_rmse", "yaw_rate_rmse", "base_height_std")
# Paper Table 2 (Yuna, live sim2sim): uncorrected, corrected, relative improvement (%)
PAPER_TABLE2 = {"joint_mae": (6.57, 5.45, 17.4), "root_vel_rmse": (0.479, 0.413, 13.9),
                "yaw_rate_rmse": (0.896, 0.651, 27.5), "base_height_std": (2.12, 1.72, 18.7),
                "foot_slip": (29.29, 24.30, 17.5)}
GOAL_KEYS = ("joint_mae", "yaw_rate_rmse", "foot_slip")       # the improvement goals
# how to read Table 2 (metrics.tracking): is it stepping, is it keeping up with its reference?
READING_KEYS = ("near_ground_share", "ref_near_ground_share", "foot_slip_soft", "root_speed", "ref_root_speed",
                "touching_share", "foot_slip_touching")


# ----------------------------------------------------------------------------------------- policies
@dataclass
class Policy:
    """A loaded tracker: ``kind`` student|teacher, its config, and ``act(td) → action [N, nj]``."""

    kind: str
    cfg: object
    run: str
    net: torch.nn.Module
    layout: dict | None = None

    def act(self, td) -> torch.Tensor:
        with torch.no_grad():
            if self.kind == "student":
                return self.net(td["student_obs"])
            return self.net(td["observation"], td["privileged"])

    def make_env(self, cfg, clips, noise: bool, seed: int = 0):
        from xmorph.track.ppo import make_env
        from xmorph.track.student import make_student_env

        if self.kind == "student":
            env, _ = make_student_env(cfg, self.layout, clips=clips, num_envs=len(clips), seed=seed, noise=noise)
        else:
            env = make_env(cfg, clips, len(clips), seed)
        env.base_env.prior_override = 0.0
        return env


def load_policy(run: str | Path, recipe: str | None = None, profile: str | None = None) -> Policy:
    """A student or teacher run folder (or its checkpoint file)."""
    p = Path(run)
    ckpt = p / "checkpoint.pt" if p.is_dir() else p
    if not ckpt.is_file():
        raise XMorphError(f"--policy {run}: no checkpoint.pt there")
    state = torch.load(ckpt, weights_only=False)
    if state.get("kind") == "student":
        from xmorph.track.student import load_student

        net, state = load_student(ckpt)
        return Policy("student", state["cfg"], str(run), net, state["layout"])
    if "actor" not in state:
        raise XMorphError(f"{ckpt}: neither a student nor a teacher checkpoint")
    from xmorph.track.config import load_track_config
    from xmorph.track.student import _upgrade

    trained_with = state.get("recipe")
    stored = _upgrade(state["cfg"]) if "cfg" in state else None      # newer teacher checkpoints hold their config
    if not recipe and stored is not None:
        return Policy("teacher", stored, str(run), None, None)       # net bound to the env in evaluate()
    recipe = recipe or trained_with
    if not recipe:
        raise XMorphError(f"{ckpt} is a teacher checkpoint: give --recipe (and --profile) it was trained with")
    cfg = load_track_config(recipe, profile=profile)
    if stored is not None:
        _warn_physics_change(ckpt, stored.env, trained_with, cfg.env, recipe)
    elif trained_with and str(recipe) != str(trained_with) and Path(trained_with).is_file():
        _warn_physics_change(ckpt, load_track_config(trained_with, profile=profile).env, trained_with, cfg.env, recipe)
    return Policy("teacher", cfg, str(run), None, None)


PHYSICS_KEYS = ("kp", "kd", "joint_damping", "action_clip", "action_offset", "contact_threshold")


def _warn_physics_change(ckpt, trained, trained_file, given, given_file) -> None:
    """Log the ``env`` settings that change the simulated robot between the training recipe and ``--recipe``."""
    changed = [f"env.{k} {getattr(trained, k)} → {getattr(given, k)}" for k in PHYSICS_KEYS
               if getattr(trained, k) != getattr(given, k)]
    if changed:
        logging.getLogger("xmorph.eval").warning(
            "%s was trained with %s; --recipe %s simulates another robot (%s): pass the training recipe to "
            "evaluate it as trained", ckpt, trained_file, given_file, ", ".join(changed))


def _fresh_synth(refs: str, cfg, spec) -> tuple[list[MotionClip], str]:
    import dataclasses

    from xmorph.track.reference import synthesize_references

    seed = refs.partition(":")[2]
    if not seed.lstrip("-").isdigit():
        raise XMorphError(f"--refs {refs}: expected synth:SEED with an integer seed, e.g. synth:777")
    if cfg.references.source != "synth":
        raise XMorphError(f"--refs {refs}: the recipe's track.references.source is {cfg.references.source!r}, not "
                          "'synth' — pass a folder of clips instead")
    if int(seed) == cfg.references.seed:
        raise XMorphError(f"--refs {refs}: that is the recipe's own seed (its training clips) — pick another")
    clips = synthesize_references(spec, dataclasses.replace(cfg.references, seed=int(seed)))
    return clips, f"the recipe's synthesized set drawn with seed {seed} ({len(clips)} clips; only 'stand' repeats)"


def load_refs(refs: str | Path | None, cfg, spec) -> tuple[list[MotionClip], str]:
    """Clips of ``refs`` — a folder of .npz, one .npz, or ``synth:SEED``: the recipe's whole synthesized
    reference set drawn again with that seed (clips never trained on; only ``stand`` is the same under any
    seed) — or, without ``refs``, the recipe's held-out split (else its training clips)."""
    if refs and str(refs).startswith("synth:"):
        return _fresh_synth(str(refs), cfg, spec)
    if refs:
        path = Path(refs)
        files = [path] if path.is_file() else sorted(path.glob("*.npz"))
        if not files:
            raise XMorphError(f"--refs {refs}: no .npz clips there")
        clips = [MotionClip.load(f) for f in files]
        for c in clips:
            c.check_robot(spec, str(c.name))
        return clips, str(refs)
    from xmorph.track.reference import load_references

    fps = 1.0 / (spec.sim_dt * spec.decimation)
    train, held = load_references(cfg.references, spec, fps)
    return (held, "held-out split of the recipe") if held else (train, "training clips (the recipe holds none out)")


class _FixedStarts:
    """Sampler stand-in: world i starts clip i at frame 0 (evaluation is not adaptive)."""

    def __init__(self, num_clips: int):
        self.num_clips = num_clips

    def sample(self, n, generator):
        return torch.arange(n) % self.num_clips, torch.zeros(n, dtype=torch.long)

    def update(self, *args, **kwargs):
        pass

    def state_dict(self):
        return {}

    def load_state_dict(self, state):
        pass


# ----------------------------------------------------------------------------------------- rollouts
@dataclass(frozen=True)
class EvalProtocol:
    """How trackers are run and scored (see the module docstring): domain randomisation and observation noise
    on or off, episodes of ``window_s`` seconds (0: whole clips), the termination terms that end no episode
    (``("root_drift",)``: the live protocol), the randomiser's seed, and the seconds of each clip left unscored
    at its start and end. The default is the ablation stage's: whole clips, every term ends an episode."""

    randomise: bool = False
    window_s: float = 0.0
    ignore_terminations: tuple[str, ...] = ()
    seed: int = 0
    skip_start_s: float = 0.0
    skip_end_s: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "ignore_terminations", tuple(self.ignore_terminations))
        if self.window_s < 0 or self.skip_start_s < 0 or self.skip_end_s < 0:
            raise XMorphError(f"window {self.window_s} s, skip {self.skip_start_s} / {self.skip_end_s} s: "
                              "none may be negative")

    def record(self) -> dict:
        """The settings every result carries (JSON)."""
        return {"randomise": self.randomise, "window_s": self.window_s,
                "ignore_terminations": list(self.ignore_terminations)}


WHOLE_CLIPS = EvalProtocol()     # the default: whole clips, randomisation off, every termination ends an episode


@dataclass
class Rollout:
    name: str
    reference: MotionClip
    executed: MotionClip
    fell: bool
    reasons: list[str] = field(default_factory=list)
    clip_s: float = 0.0
    metrics: dict = field(default_factory=dict)


def kept_terminations(terminations, ignore, source: str = "--ignore-termination") -> list:
    """The termination terms of ``terminations`` (a config's list) not named in ``ignore`` (term names). A name
    that is not among them is an error naming ``source`` (where the names came from), except ``root_drift``
    (the live default, which some recipes lack)."""
    names, ignore = {t.term for t in terminations}, set(ignore)
    unknown = ignore - names - {"root_drift"}
    if unknown:
        raise XMorphError(f"{source} {', '.join(sorted(unknown))}: the recipe's terminations are "
                          f"{', '.join(sorted(names))}")
    return [t for t in terminations if t.term not in ignore]


def eval_config(cfg, clips, control_dt: float, protocol: EvalProtocol):
    """The track config ``cfg`` set up to run ``clips`` once each under ``protocol``: one world per clip, no
    start or observation noise, episodes as long as the longest clip, randomisation only if asked for."""
    cfg = copy.deepcopy(cfg)
    cfg.terminations = kept_terminations(cfg.terminations, protocol.ignore_terminations)
    cfg.env.init_noise = {k: 0.0 for k in cfg.env.init_noise}
    cfg.env.observation_noise = False
    cfg.env.num_envs = len(clips)
    longest = max(c.duration for c in clips)
    cfg.env.episode_s = longest + 10 * control_dt
    if not protocol.randomise:
        cfg.randomisation = {}
    return cfg


def rollout(policy: Policy, clips: list[MotionClip], protocol: EvalProtocol = WHOLE_CLIPS) -> list[Rollout]:
    """Run ``policy`` on every clip (one world each, in parallel) under ``protocol`` (its windows aside:
    :func:`windows` cuts the clips beforehand); see the module docstring."""
    from xmorph.spec import load_robot

    spec = load_robot(policy.cfg.robot)
    cfg = eval_config(policy.cfg, clips, spec.sim_dt * spec.decimation, protocol)
    env = policy.make_env(cfg, clips, noise=protocol.randomise, seed=protocol.seed)
    base = env.base_env
    if policy.kind == "teacher":
        from xmorph.track.student import _load_teacher_mean, teacher_checkpoint

        policy.net = _load_teacher_mean(cfg, teacher_checkpoint(policy.run), env)
    base.sampler = _FixedStarts(base.library.num_clips)
    from xmorph.track.env import _torch_threads

    with _torch_threads(max(1, cfg.env.torch_threads)):     # tiny [N, ·] ops and MLPs: 1 thread is fastest
        return _run(env, base, policy, cfg, spec)


def _run(env, base, policy, cfg, spec) -> list[Rollout]:
    from torchrl.envs.utils import step_mdp

    from xmorph.track import terms as T

    td = env.reset()
    lengths = base.library.lengths.clone()
    n = base.N
    qs, ps, rs = [base.s.q.clone()], [base.s.root_pos.clone()], [base.s.root_quat.clone()]
    alive = torch.ones(n, dtype=torch.bool)
    frames = lengths.clone()
    fell = torch.zeros(n, dtype=torch.bool)
    reasons: list[list[str]] = [[] for _ in range(n)]
    for k in range(int(lengths.max()) - 1):
        td["action"] = policy.act(td)
        td = env.step(td)
        nxt = td["next"]
        qs.append(base.s.q.clone())
        ps.append(base.s.root_pos.clone())
        rs.append(base.s.root_quat.clone())
        done = nxt["done"].reshape(n)
        term = nxt["terminated"].reshape(n)
        newly = alive & done
        if bool((newly & term).any()):
            for t in cfg.terminations:
                hit = T.TERMINATIONS[t.term](base, **t.params)
                for i in torch.nonzero(newly & term & hit).flatten().tolist():
                    reasons[i].append(t.label)
        fell |= newly & term
        frames[newly] = k + 2
        alive &= ~done
        if not bool(alive.any()):
            break
        td = step_mdp(td)
    q, p, r = torch.stack(qs, 1), torch.stack(ps, 1), torch.stack(rs, 1)
    fps = 1.0 / base.control_dt
    lib = base.library
    out = []
    for i in range(n):
        f = int(frames[i])
        o = int(lib.offsets[i])
        ref = MotionClip.from_arrays(lib.data["joint_pos"][o:o + f].double(), lib.data["root_pos"][o:o + f].double(),
                                     lib.data["root_quat"][o:o + f].double(), robot=spec.name,
                                     joint_names=list(spec.joint_names), fps=fps, name=lib.names[i])
        exe = MotionClip.from_arrays(q[i, :f].double(), p[i, :f].double(), r[i, :f].double(), robot=spec.name,
                                     joint_names=list(spec.joint_names), fps=fps, name=f"{lib.names[i]} (executed)")
        out.append(Rollout(lib.names[i], ref, exe, bool(fell[i]), reasons[i], float(lengths[i] - 1) / fps))
    return out


def score(rollouts: list[Rollout], spec, skip_start_s: float = 0.0, skip_end_s: float = 0.0) -> dict:
    """Per-clip Table 2 metrics (in place on the rollouts), the pooled row and each joint's error pooled over
    the clips scored (``joints``: :func:`~xmorph.metrics.tracking.joint_errors`; empty when none was)."""
    from xmorph.metrics.params import MetricsError, TrackingMetricParams
    from xmorph.metrics.tracking import joint_errors, tracking_metrics

    params = TrackingMetricParams(skip_start_s=skip_start_s, skip_end_s=skip_end_s)
    rows = []
    for ro in rollouts:
        try:
            m = tracking_metrics(ro.reference, ro.executed, spec, params) if ro.executed.num_frames >= 3 else None
        except MetricsError:
            m = None
        if m is None:
            m = {k: float("nan") for k in TABLE2 + READING_KEYS} | {"frames": 0}
        ro.metrics = m
        rows.append({"clip": ro.name, **{k: m[k] for k in TABLE2 + READING_KEYS}, "frames": int(m["frames"]),
                     "fell": ro.fell, "fall_reasons": ro.reasons,
                     "survived_s": (ro.executed.num_frames - 1) / ro.executed.fps, "clip_s": ro.clip_s})
    pooled = {}
    w = torch.tensor([float(r["frames"]) for r in rows], dtype=torch.float64)
    for k in TABLE2 + READING_KEYS:
        v = torch.tensor([r[k] for r in rows], dtype=torch.float64)
        ok = torch.isfinite(v) & (w > 0)
        if not bool(ok.any()):
            pooled[k] = float("nan")
        elif k in RMSE_KEYS:
            pooled[k] = math.sqrt(float((w[ok] * v[ok].square()).sum() / w[ok].sum()))
        else:
            pooled[k] = float((w[ok] * v[ok]).sum() / w[ok].sum())
    falls = sum(r["fell"] for r in rows)
    pooled |= {"frames": int(w.sum()), "falls": falls, "fall_rate": falls / max(1, len(rows)), "clips": len(rows)}
    scored = [(ro.reference, ro.executed) for ro, r in zip(rollouts, rows) if r["frames"] > 0]
    return {"clips": rows, "pooled": pooled, "joints": joint_errors(scored, spec, params) if scored else {}}


def windows(clips: list[MotionClip], window_s: float) -> list[MotionClip]:
    """Each clip cut into consecutive ``window_s`` windows named ``name@start_s`` (see the module docstring)."""
    out = []
    for c in clips:
        n = max(2, int(round(window_s * c.fps)))
        for a in range(0, c.num_frames, n):
            if c.num_frames - a >= max(2, n // 2) or a == 0:
                w = c.slice(a, min(a + n, c.num_frames))
                w.name = f"{c.name}@{a / c.fps:.0f}s"
                out.append(w)
    return out


def _policy_rollouts(run, refs, protocol: EvalProtocol, recipe, profile):
    """(policy, spec, refs description, rollouts) of the tracker ``run`` on ``refs`` under ``protocol``."""
    from xmorph.spec import load_robot

    policy = load_policy(run, recipe, profile)
    spec = load_robot(policy.cfg.robot)
    clips, source = load_refs(refs, policy.cfg, spec)
    if protocol.window_s > 0:
        clips = windows(clips, protocol.window_s)
    return policy, spec, source, rollout(policy, clips, protocol)


def _scored(run, policy, spec, source: str, protocol: EvalProtocol, rollouts: list[Rollout]) -> dict:
    return {"policy": str(run), "kind": policy.kind, "robot": spec.name, "refs": source, "prior": 0.0,
            **protocol.record(), **score(rollouts, spec, protocol.skip_start_s, protocol.skip_end_s)}


def evaluate_tracker(run, refs=None, protocol: EvalProtocol = WHOLE_CLIPS, recipe=None, profile=None,
                     video: str | Path | None = None, video_size: tuple[int, int] = (320, 240)) -> dict:
    """Table 2 metrics of the tracker ``run`` on ``refs`` under ``protocol`` (see the module docstring)."""
    policy, spec, source, ros = _policy_rollouts(run, refs, protocol, recipe, profile)
    result = _scored(run, policy, spec, source, protocol, ros)
    if video:
        result["video"] = write_best_worst(ros, video, size=video_size)
    return result


def common_frames(a: list[Rollout], b: list[Rollout]) -> tuple[list[Rollout], list[Rollout]]:
    """The rollouts of two trackers on the same clips, each pair cut to the frames both ran (the shorter
    survival). Scored, they compare the trackers on the same reference frames: a tracker that falls early on
    a hard clip no longer leaves the hard part out of its own metrics only."""
    if [r.name for r in a] != [r.name for r in b]:
        raise XMorphError("common_frames: the two trackers ran different clips")
    out_a, out_b = [], []
    for x, y in zip(a, b):
        n = min(x.executed.num_frames, y.executed.num_frames)
        for r, out in ((x, out_a), (y, out_b)):
            out.append(replace(r, reference=r.reference.slice(0, n), executed=r.executed.slice(0, n), metrics={}))
    return out_a, out_b


def write_best_worst(rollouts: list[Rollout], out: str | Path, size: tuple[int, int] = (320, 240)) -> dict:
    """Worst | best clip (falls rank worst, then by joint MAE), each the executed motion (solid) with its
    reference as a ghost."""
    import os

    import numpy as np

    from xmorph.viz.video import ClipVideo, _write

    finite = [r for r in rollouts if math.isfinite(r.metrics.get("joint_mae", float("nan")))]
    if not finite:
        raise XMorphError("no clip ran long enough to be rendered")
    order = sorted(finite, key=lambda r: (r.fell, r.metrics["joint_mae"]))     # survivors first, then by MAE
    picks = [("worst", order[-1]), ("best", order[0])] if len(order) > 1 else [("only", order[0])]
    videos = [ClipVideo([r.executed, r.reference], layout="overlay", width=size[0], height=size[1],
                        labels=[f"{tag}: {r.name}  MAE {r.metrics['joint_mae']:.1f} deg" + ("  FELL" if r.fell else "")
                                + "  (ghost: reference)"]) for tag, r in picks]
    out = Path(out)
    if out.suffix.lower() not in (".mp4", ".gif"):
        raise XMorphError(f"--video {out}: give a .mp4 or .gif path")
    try:
        n = max(v.num_frames for v in videos)

        def frames():
            its = [v.frames() for v in videos]
            last = [None] * len(its)
            for _ in range(n):
                for j, it in enumerate(its):
                    last[j] = next(it, last[j])
                yield np.concatenate(last, axis=1)

        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
        _write(tmp, frames(), videos[0].fps, out.suffix.lower())
        os.replace(tmp, out)
    finally:
        for v in videos:
            v.close()
    return {"out": str(out), "frames": n, "clips": {tag: r.name for tag, r in picks}}


# ----------------------------------------------------------------------------------------- ablation
def improvement_rows(a: dict, b: dict) -> dict:
    """Per Table 2 metric: the pooled values of tracker A (uncorrected references) and B (corrected), the
    relative improvement (A − B) / A (%), the paper's row and, for :data:`GOAL_KEYS`, ``goal_met``."""
    rows = {}
    for k in TABLE2:
        va, vb = a[k], b[k]
        rel = 100.0 * (va - vb) / va if va and math.isfinite(va) and math.isfinite(vb) else float("nan")
        pu, pc, pr = PAPER_TABLE2[k]
        rows[k] = {"uncorrected": va, "corrected": vb, "improvement_pct": rel, "paper_uncorrected": pu,
                   "paper_corrected": pc, "paper_improvement_pct": pr,
                   "better_than_paper_corrected": bool(math.isfinite(vb) and vb < pc),
                   **({"goal_met": bool(math.isfinite(rel) and rel >= pr)} if k in GOAL_KEYS else {})}
    return rows


def compare_trackers(run_a, run_b, refs=None, protocol: EvalProtocol = WHOLE_CLIPS, recipe=None,
                     profile=None) -> dict:
    """Paper Table 2 layout: tracker A (uncorrected references) vs B (corrected), same reference stream and
    ``protocol``.

    ``table``: :func:`improvement_rows` over all the frames each tracker ran. ``matched``: the same over the
    frames both ran (:func:`common_frames`) — on clips where one tracker falls early, the other's metrics
    otherwise also cover the part the first never reached."""
    pa, spec, source, ra = _policy_rollouts(run_a, refs, protocol, recipe, profile)
    pb, spec_b, _, rb = _policy_rollouts(run_b, refs, protocol, recipe, profile)
    if spec.name != spec_b.name:
        raise XMorphError(f"--compare: {run_a} tracks {spec.name}, {run_b} {spec_b.name}")
    a, b = (_scored(run, p, spec, source, protocol, r) for run, p, r in ((run_a, pa, ra), (run_b, pb, rb)))
    ca, cb = (score(r, spec, protocol.skip_start_s, protocol.skip_end_s)["pooled"] for r in common_frames(ra, rb))
    return {"uncorrected": a, "corrected": b, "table": improvement_rows(a["pooled"], b["pooled"]),
            "matched": {"table": improvement_rows(ca, cb), "frames": ca["frames"]}, "robot": spec.name,
            "refs": source, **protocol.record(),
            "falls": {"uncorrected": a["pooled"]["falls"], "corrected": b["pooled"]["falls"]}}
