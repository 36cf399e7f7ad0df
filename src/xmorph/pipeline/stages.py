"""The pipeline's stages, in order. Each is a plain function ``run(ctx) -> metrics dict``.

A stage reads the directories of the stages it depends on (``ctx.inputs[name]``), writes into its own
directory ``ctx.out`` and returns a small dict of figures for the report. Training stages pass
``resume=ctx.resume`` so a killed run picks up inside the stage. Add a stage by writing a function
and appending a :class:`Stage` to :data:`STAGES`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from xmorph.errors import XMorphError


@dataclass
class StageContext:
    """What a stage gets: the recipe, its stage config, the input stage dirs and its own output dir."""

    recipe: Any
    out: Path
    inputs: dict[str, Path]
    resume: bool
    progress: bool = True

    @property
    def task(self):
        return self.recipe.task

    def config(self, section: str):
        return self.recipe.config(section)


@dataclass(frozen=True)
class Stage:
    name: str
    run: Callable[[StageContext], dict]
    needs: tuple[str, ...] = ()
    sections: tuple[str, ...] = field(default=())  # recipe sections whose contents key the cache
    help: str = ""


def _clips(path: Path) -> list:
    """Every xmorph clip (``*.npz``) in ``path``, by name."""
    from xmorph.motion.clip import MotionClip

    return [MotionClip.load(p) for p in sorted(Path(path).glob("*.npz"))]


def _save_all(clips: list, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for clip in clips:
        clip.save(out / f"{clip.name}.npz")


# ------------------------------------------------------------------------------------------ stages
def run_library(ctx: StageContext) -> dict:
    """Synthesized motion libraries of the source (G1) and target robot, plus any imported source clips."""
    from xmorph.motion.formats import import_motion
    from xmorph.motion.resample import resample
    from xmorph.motion.synth.library import build_library

    cfg = ctx.config("library")
    figures = {}
    for side, spec, minutes in (("source", ctx.task.source, cfg.source_minutes),
                                ("target", ctx.task.target, cfg.target_minutes)):
        index = build_library(spec, minutes, ctx.out / side, seed=cfg.seed, fps=cfg.fps)
        figures[f"{side}_clips"] = len(index["clips"])
    imported = 0
    for path in cfg.source_files:
        _, clips = import_motion(path, robot=ctx.task.source.name)
        for clip in clips:
            clip = resample(clip, cfg.fps) if clip.fps != cfg.fps else clip
            clip.name = f"imported_{clip.name}"
            clip.save(ctx.out / "source" / "clips" / f"{clip.name}.npz")
            imported += 1
    figures["imported_source_clips"] = imported
    return figures


def run_retarget_train(ctx: StageContext) -> dict:
    from xmorph.retarget.config import PROFILES, build_config
    from xmorph.retarget.train import train

    lib = ctx.inputs["library"]
    preset = ctx.recipe.profile if ctx.recipe.profile in PROFILES else "full"  # the stage's own sized preset
    cfg = build_config(ctx.recipe.sections.get("retarget"), task=ctx.task.name, profile=preset,
                       file=str(ctx.recipe.file))
    summary = train(ctx.task, cfg, _clips(lib / "source" / "clips"), _clips(lib / "target" / "clips"),
                    ctx.out, resume=ctx.resume, progress=ctx.progress)
    return {k: summary[k] for k in ("steps", "best_val", "seconds") if k in summary}


def run_retarget(ctx: StageContext) -> dict:
    """Retarget every source clip with the best checkpoint: raw target references + their sources."""
    from xmorph.retarget.infer import retarget_clips

    sources = _clips(ctx.inputs["library"] / "source" / "clips")
    raw = retarget_clips(ctx.inputs["retarget_train"] / "best.pt", sources)
    for clip, src in zip(raw, sources):
        clip.name = src.name
    _save_all(raw, ctx.out / "raw")
    _save_all(sources, ctx.out / "source")
    return {"clips": len(raw), "frames": sum(c.num_frames for c in raw)}


def run_correct_train(ctx: StageContext) -> dict:
    from xmorph.correct.config import PROFILES, CorrectConfig
    from xmorph.correct.train import train_corrector

    preset = ctx.recipe.profile if ctx.recipe.profile in PROFILES else None  # the stage's own sized preset
    cfg = CorrectConfig.from_mapping(ctx.recipe.sections.get("correct"), str(ctx.recipe.file), "correct", profile=preset)
    summary = train_corrector(_clips(ctx.inputs["retarget"] / "raw"), ctx.task.target, cfg, ctx.out,
                              resume=ctx.resume, task=ctx.task.name)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_correct(ctx: StageContext) -> dict:
    """Correct every raw reference; also writes (source, corrected) pairs for the causal student."""
    from xmorph.causal.data import Pair, save_pairs
    from xmorph.correct.train import correct_clip, load_corrector
    from xmorph.motion.clip import MotionClip

    raw_dir = ctx.inputs["retarget"]
    corrector = load_corrector(ctx.inputs["correct_train"], ctx.task.target)  # best.pt, else last.pt; loaded once
    corrected, pairs = [], []
    for raw in _clips(raw_dir / "raw"):
        fixed = correct_clip(corrector, raw, ctx.task.target)
        fixed.name = raw.name
        corrected.append(fixed)
        pairs.append(Pair(raw.name, MotionClip.load(raw_dir / "source" / f"{raw.name}.npz"), fixed))
    _save_all(corrected, ctx.out / "corrected")
    save_pairs(ctx.out / "pairs", pairs)
    return {"clips": len(corrected)}


def run_causal_train(ctx: StageContext) -> dict:
    from xmorph.causal.data import load_pairs
    from xmorph.causal.trainer import train_causal

    summary = train_causal(load_pairs(ctx.inputs["correct"] / "pairs"), ctx.out, ctx.config("causal"),
                           ctx.task.target.joint_limits, task=ctx.task.name, resume=ctx.resume)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_track_teacher(ctx: StageContext) -> dict:
    from xmorph.track.ppo import train_teacher

    clips = _clips(ctx.inputs["correct"] / "corrected")
    summary = train_teacher(ctx.config("track"), ctx.out, resume=ctx.resume, clips=clips, progress=ctx.progress)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_track_student(ctx: StageContext) -> dict:
    """Distil the teacher into the deployable student (DAgger) and export it (TorchScript + layout JSON)."""
    from xmorph.track.export import export_student
    from xmorph.track.student import train_student

    clips = _clips(ctx.inputs["correct"] / "corrected")
    summary = train_student(ctx.config("track"), ctx.inputs["track_teacher"], ctx.out, resume=ctx.resume, clips=clips,
                            progress=ctx.progress)
    summary["export"] = export_student(ctx.out)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_evaluate_tracker(ctx: StageContext) -> dict:
    """Table 2 tracking metrics of the student on the corrected references, randomisation off and on."""
    from xmorph.track.evaluate import evaluate_tracker

    refs = ctx.inputs["correct"] / "corrected"
    off = evaluate_tracker(ctx.inputs["track_student"], refs=refs)
    on = evaluate_tracker(ctx.inputs["track_student"], refs=refs, randomise=True)
    return {"tracking": off.get("pooled", off), "tracking_randomised": on.get("pooled", on)}


def run_evaluate(ctx: StageContext) -> dict:
    """Reference quality of raw vs corrected references (paper Table 1 layout)."""
    from xmorph.metrics import reference_metrics_batch

    spec = ctx.task.target
    raw = reference_metrics_batch(_clips(ctx.inputs["retarget"] / "raw"), spec)
    corrected = reference_metrics_batch(_clips(ctx.inputs["correct"] / "corrected"), spec)
    return {"reference_raw": raw, "reference_corrected": corrected}


STAGES: list[Stage] = [
    Stage("library", run_library, (), ("library",), "synthesized source/target motion libraries"),
    Stage("retarget_train", run_retarget_train, ("library",), ("retarget",), "train the offline retargeter"),
    Stage("retarget", run_retarget, ("library", "retarget_train"), (), "retarget the source clips"),
    Stage("correct_train", run_correct_train, ("retarget",), ("correct",), "train the physics-aware corrector"),
    Stage("correct", run_correct, ("retarget", "correct_train"), (), "correct the raw references"),
    Stage("causal_train", run_causal_train, ("correct",), ("causal",), "train the causal (streaming) retargeter"),
    Stage("track_teacher", run_track_teacher, ("correct",), ("track",), "train the privileged PPO tracker"),
    Stage("track_student", run_track_student, ("correct", "track_teacher"), ("track",), "distil the deployable student"),
    Stage("evaluate", run_evaluate, ("retarget", "correct"), ("metrics",), "reference metrics, raw vs corrected"),
    Stage("evaluate_tracker", run_evaluate_tracker, ("correct", "track_student"), ("metrics",),
          "tracking metrics of the student (Table 2)"),
]


def stage_names() -> list[str]:
    return [s.name for s in STAGES]


def get_stage(name: str) -> Stage:
    for s in STAGES:
        if s.name == name:
            return s
    from xmorph.errors import closest

    raise XMorphError(f"unknown stage {name!r} — {closest(name, stage_names())}")
