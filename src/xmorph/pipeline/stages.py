"""The pipeline's stages, in order. Each is a plain function ``run(ctx) -> metrics dict``.

A stage reads the directories of the stages it depends on (``ctx.inputs[name]``), writes into its own
directory ``ctx.out`` and returns a small dict of figures for the report. Training stages pass
``resume=ctx.resume`` so a killed run picks up inside the stage. Add a stage by writing a function
and appending a :class:`Stage` to :data:`STAGES`.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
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
    optional: bool = False  # runs only when named in ``--stages`` (hours of training beyond the default pipeline)


SPLIT = "split.json"  # written by the library stage: {"train": [source clip names], "held_out": [...]}


def _clips(path: Path, names: list[str] | None = None) -> list:
    """The xmorph clips (``*.npz``) in ``path`` by file name — all of them, or those whose clip name is in ``names``."""
    from xmorph.motion.clip import MotionClip

    clips = [MotionClip.load(p) for p in sorted(Path(path).glob("*.npz"))]
    if names is None:
        return clips
    keep = set(names)
    return [c for c in clips if c.name in keep]


def _split(ctx: StageContext, side: str) -> list[str]:
    """Source clip names of the library's ``train`` or ``held_out`` side (the library stage's split.json)."""
    return json.loads((ctx.inputs["library"] / SPLIT).read_text())[side]


def _held_out(ctx: StageContext) -> list[str]:
    held = _split(ctx, "held_out")
    if not held:
        raise XMorphError(f"{ctx.recipe.file}: library.held_out leaves no held-out source clip to evaluate on — "
                          "raise library.held_out or library.source_minutes")
    return held


def _save_all(clips: list, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for clip in clips:
        clip.save(out / f"{clip.name}.npz")


# ------------------------------------------------------------------------------------------ stages
def run_library(ctx: StageContext) -> dict:
    """Synthesized motion libraries of the source (G1) and target robot, plus any imported source clips."""
    from xmorph.motion.dataset import split_by_clip
    from xmorph.motion.formats import import_motion
    from xmorph.motion.resample import resample
    from xmorph.motion.synth.library import build_library
    from xmorph.spec.yaml_io import write_text_atomic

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
    names = sorted(c.name for c in _clips(ctx.out / "source" / "clips"))
    train, held = split_by_clip(names, cfg.held_out, cfg.seed)
    write_text_atomic(ctx.out / SPLIT, json.dumps({"train": train, "held_out": held}, indent=1))
    figures.update(train_source_clips=len(train), held_out_source_clips=len(held))
    return figures


def run_retarget_train(ctx: StageContext) -> dict:
    from xmorph.retarget.config import PROFILES, build_config
    from xmorph.retarget.train import train

    lib = ctx.inputs["library"]
    preset = ctx.recipe.preset(PROFILES) or "full"  # the stage's own sized preset along the profile chain
    cfg = build_config(ctx.recipe.sections.get("retarget"), task=ctx.task.name, profile=preset,
                       file=str(ctx.recipe.file))
    summary = train(ctx.task, cfg, _clips(lib / "source" / "clips", _split(ctx, "train")), _clips(lib / "target" / "clips"),
                    ctx.out, resume=ctx.resume, progress=ctx.progress)
    return {k: summary[k] for k in ("steps", "stopped_by", "best_val", "seconds") if k in summary}


def run_retarget(ctx: StageContext) -> dict:
    """Retarget every source clip (both sides of the split) with the best checkpoint: raw target references +
    their sources."""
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

    preset = ctx.recipe.preset(PROFILES)  # the stage's own sized preset along the profile chain
    cfg = CorrectConfig.from_mapping(ctx.recipe.sections.get("correct"), str(ctx.recipe.file), "correct", profile=preset)
    summary = train_corrector(_clips(ctx.inputs["retarget"] / "raw", _split(ctx, "train")), ctx.task.target, cfg, ctx.out,
                              resume=ctx.resume, task=ctx.task.name, feet=ctx.task.target_contacts)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_correct(ctx: StageContext) -> dict:
    """Correct every raw reference (then re-step its legs when the recipe's ``restep.enabled``); also writes
    (source, corrected) pairs for the causal student. The figures record the ``restep`` settings, which
    :func:`xmorph.interfaces.skill.text_to_reference` applies to the clips it corrects with this run."""
    from xmorph.causal.data import Pair, save_pairs
    from xmorph.correct.train import correct_clip, load_corrector
    from xmorph.motion.clip import MotionClip

    raw_dir = ctx.inputs["retarget"]
    corrector = load_corrector(ctx.inputs["correct_train"], ctx.task.target)  # best.pt, else last.pt; loaded once
    restep = ctx.config("restep")
    corrected, pairs = [], []
    for raw in _clips(raw_dir / "raw"):
        fixed = correct_clip(corrector, raw, ctx.task.target, restep)
        fixed.name = raw.name
        corrected.append(fixed)
        pairs.append(Pair(raw.name, MotionClip.load(raw_dir / "source" / f"{raw.name}.npz"), fixed))
    _save_all(corrected, ctx.out / "corrected")
    save_pairs(ctx.out / "pairs", pairs)
    return {"clips": len(corrected), "restep": asdict(restep)}


def recorded_restep(folder: Path):
    """The :class:`~xmorph.correct.restep.RestepConfig` that the ``correct`` stage in ``folder`` applied (its
    ``stage.json`` records it), so that clips corrected later with the same run match its references."""
    from xmorph.correct.restep import RestepConfig
    from xmorph.pipeline.runner import DONE, read_record

    done = Path(folder) / DONE
    if not done.is_file():
        raise XMorphError(f"{folder}: the run's correct stage has not finished — its restep: settings decide how "
                          "clips are corrected with this run; run it (`xmorph run RECIPE --stages correct`)")
    figures = read_record(folder).get("figures", {})
    if "restep" not in figures:
        raise XMorphError(f"{done}: no 'restep' record (a correct stage from before xmorph recorded it) — re-run "
                          "the stage: `xmorph run RECIPE --from correct`")
    return RestepConfig.from_mapping(figures["restep"], str(done), "figures.restep")


def run_causal_train(ctx: StageContext) -> dict:
    from xmorph.causal.data import load_pairs
    from xmorph.causal.trainer import train_causal

    train = set(_split(ctx, "train"))
    pairs = [p for p in load_pairs(ctx.inputs["correct"] / "pairs") if p.name in train]
    summary = train_causal(pairs, ctx.out, ctx.config("causal"),
                           ctx.task.target.joint_limits, task=ctx.task.name, resume=ctx.resume)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_track_teacher(ctx: StageContext) -> dict:
    from xmorph.track.ppo import train_teacher

    clips = _clips(ctx.inputs["correct"] / "corrected", _split(ctx, "train"))
    summary = train_teacher(ctx.config("track"), ctx.out, resume=ctx.resume, clips=clips, progress=ctx.progress)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_track_student(ctx: StageContext) -> dict:
    """Distil the teacher into the deployable student (DAgger) and export it (TorchScript + layout JSON)."""
    from xmorph.track.export import export_student
    from xmorph.track.student import train_student

    clips = _clips(ctx.inputs["correct"] / "corrected", _split(ctx, "train"))
    summary = train_student(ctx.config("track"), ctx.inputs["track_teacher"], ctx.out, resume=ctx.resume, clips=clips,
                            progress=ctx.progress)
    summary["export"] = export_student(ctx.out)
    return {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}


def run_evaluate_tracker(ctx: StageContext) -> dict:
    """Table 2 tracking metrics of the student on the held-out corrected references, randomisation off (and
    on, ``metrics.randomised``); ``tracked.mp4``: its worst | best held-out clip with the reference as a ghost."""
    from xmorph.track.evaluate import EvalProtocol, evaluate_tracker

    held = _held_out(ctx)
    refs = ctx.out / "held_out_refs"
    _save_all(_clips(ctx.inputs["correct"] / "corrected", held), refs)
    off = evaluate_tracker(ctx.inputs["track_student"], refs=refs, video=ctx.out / "tracked.mp4")
    figures = {"held_out_clips": held, "tracking": off.get("pooled", off), "video": "tracked.mp4"}
    if ctx.config("metrics").randomised:
        on = evaluate_tracker(ctx.inputs["track_student"], refs=refs, protocol=EvalProtocol(randomise=True))
        figures["tracking_randomised"] = on.get("pooled", on)
    return figures


def run_evaluate(ctx: StageContext) -> dict:
    """Reference quality of raw vs corrected references of the held-out source clips (paper Table 1 layout)."""
    from xmorph.metrics import reference_metrics_batch

    spec, held = ctx.task.target, _held_out(ctx)
    raw = reference_metrics_batch(_clips(ctx.inputs["retarget"] / "raw", held), spec)
    corrected = reference_metrics_batch(_clips(ctx.inputs["correct"] / "corrected", held), spec)
    return {"held_out_clips": held, "reference_raw": raw, "reference_corrected": corrected}


def run_evaluate_causal(ctx: StageContext) -> dict:
    """The causal retargeter streamed frame by frame through the runtime on the held-out G1 clips, against their
    offline corrected references: joint, root velocity, yaw-rate and root height errors and Table 1's feet of
    both (:func:`xmorph.causal.evaluate.evaluate_streaming`). When the run's correct stage re-stepped its
    references, the stream re-stepped causally is scored too (``restepped``), as ``xmorph teleop --restep``
    plays it."""
    from xmorph.causal.data import load_pairs
    from xmorph.causal.evaluate import evaluate_streaming
    from xmorph.interfaces.runtime import CausalRetargeter

    held = set(_held_out(ctx))
    pairs = [p for p in load_pairs(ctx.inputs["correct"] / "pairs") if p.name in held]
    runtime = CausalRetargeter.from_run(ctx.inputs["causal_train"])
    sources, targets = [p.source for p in pairs], [p.target for p in pairs]
    result = evaluate_streaming(runtime, sources, targets, ctx.task.target)
    figures = {"held_out_clips": [p.name for p in pairs], "runtime_step_ms_mean": result["runtime_step_ms_mean"],
               "streamed": result["pooled"], "feet": result["feet"], "clips": result["clips"], "faults": result["faults"]}
    restep = recorded_restep(ctx.inputs["correct"])
    if restep.enabled:
        again = evaluate_streaming(runtime, sources, targets, ctx.task.target, restep=restep)
        figures["restepped"] = {"step_ms_mean": again["runtime_step_ms_mean"], "streamed": again["pooled"],
                                "feet": again["feet"]["streamed"]}
    return figures


def run_ablation(ctx: StageContext) -> dict:
    """The paper's ablation (Table 2): per seed of the ``ablation`` section, a teacher trained on the raw and one
    on the corrected references of the training clips, both run on the held-out corrected references."""
    from xmorph.track.ablation import run_ablation as ablate

    train, refs = _split(ctx, "train"), ctx.out / "held_out_refs"
    if not refs.is_dir():
        _save_all(_clips(ctx.inputs["correct"] / "corrected", _held_out(ctx)), refs)
    clips = {"uncorrected": [ctx.inputs["retarget"] / "raw" / f"{n}.npz" for n in train],
             "corrected": [ctx.inputs["correct"] / "corrected" / f"{n}.npz" for n in train]}
    return ablate(ctx.config("track"), clips, refs, ctx.out, ctx.config("ablation"), progress=ctx.progress)


STAGES: list[Stage] = [
    Stage("library", run_library, (), ("library",), "synthesized source/target motion libraries"),
    Stage("retarget_train", run_retarget_train, ("library",), ("retarget",), "train the offline retargeter"),
    Stage("retarget", run_retarget, ("library", "retarget_train"), (), "retarget the source clips"),
    Stage("correct_train", run_correct_train, ("library", "retarget"), ("correct",), "train the physics-aware corrector"),
    Stage("correct", run_correct, ("retarget", "correct_train"), ("restep",),
          "correct the raw references (and re-step them: recipe section restep)"),
    Stage("causal_train", run_causal_train, ("library", "correct"), ("causal",), "train the causal (streaming) retargeter"),
    Stage("track_teacher", run_track_teacher, ("library", "correct"), ("track",), "train the privileged PPO tracker"),
    Stage("track_student", run_track_student, ("library", "correct", "track_teacher"), ("track",),
          "distil the deployable student"),
    Stage("evaluate", run_evaluate, ("library", "retarget", "correct"), ("metrics",), "reference metrics, raw vs corrected"),
    Stage("evaluate_causal", run_evaluate_causal, ("library", "correct", "causal_train"), (),
          "the causal retargeter streamed on the held-out clips vs the corrected references"),
    Stage("evaluate_tracker", run_evaluate_tracker, ("library", "correct", "track_student"), ("metrics",),
          "tracking metrics of the student (Table 2)"),
    Stage("ablation", run_ablation, ("library", "retarget", "correct"), ("track", "ablation"),
          "teachers on raw vs corrected references, per seed (paper Table 2 ablation)", optional=True),
]


def stage_names() -> list[str]:
    return [s.name for s in STAGES]


def get_stage(name: str) -> Stage:
    for s in STAGES:
        if s.name == name:
            return s
    from xmorph.errors import closest

    raise XMorphError(f"unknown stage {name!r} — {closest(name, stage_names())}")
