"""``xmorph run RECIPE``: execute the stages in order, caching each by a hash of its inputs and config.

Each stage writes into ``OUT/<stage>-<hash8>/``; the hash covers the stage name, its recipe sections,
the task, the hashes of the stages it needs and xmorph's version, so a changed setting re-runs exactly
the stages it affects. A stage is done when its ``stage.json`` says so; a directory without it is an
interrupted stage, resumed (training stages resume from their last checkpoint). Then ``report.md`` and
``report.json`` gather every stage's figures.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import shutil
import time
from pathlib import Path

import xmorph
from xmorph.errors import XMorphError
from xmorph.pipeline.report import write_report
from xmorph.pipeline.stages import STAGES, Stage, StageContext, get_stage, stage_names
from xmorph.spec.recipe import Recipe, load_recipe
from xmorph.spec.yaml_io import write_text_atomic

DONE = "stage.json"


def read_record(folder: Path) -> dict:
    """The finished stage's record in ``folder`` (its ``stage.json``: stage, hash, seconds, figures)."""
    done = Path(folder) / DONE
    try:
        return json.loads(done.read_text())
    except json.JSONDecodeError as exc:
        raise XMorphError(f"{done}: not valid JSON ({exc}) — delete the file and re-run the stage "
                          f"(`xmorph run RECIPE --from {Path(folder).name.rsplit('-', 1)[0]}`)") from None


def stage_hash(recipe: Recipe, stage: Stage, upstream: dict[str, str]) -> str:
    """Hash of everything that determines ``stage``'s output.

    It covers each section both as validated and as written: a stage's built-in preset (e.g. the corrector's
    ``quick`` epochs) applies under the recipe's own values, so a value the recipe sets equal to a dataclass
    default still changes what the stage runs."""
    sections = {name: dataclasses.asdict(recipe.config(name)) for name in stage.sections}
    written = {name: recipe.sections.get(name) or {} for name in stage.sections}
    payload = {"stage": stage.name, "task": recipe.task.name, "profile": recipe.profile, "presets": list(recipe.presets),
               "sections": sections, "written": written,
               "version": xmorph.__version__,
               "needs": {n: upstream[n] for n in stage.needs}}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def plan(selected: list[str] | None, from_stage: str | None) -> list[str]:
    """The stage names to run, in pipeline order; an optional stage only when ``selected`` names it."""
    names = stage_names()
    if selected:
        for name in selected:
            get_stage(name)
        return [n for n in names if n in selected]
    names = [n for n in names if not get_stage(n).optional or n == from_stage]
    if from_stage:
        get_stage(from_stage)
        return names[names.index(from_stage):]
    return names


def default_out(recipe: Recipe, profile: str | None, out: str | Path | None) -> Path:
    """The run directory: ``out``, or ``runs/<recipe>-<profile>``."""
    return Path(out or Path("runs") / f"{recipe.name}-{profile or 'default'}")


def stage_dirs(recipe: Recipe, out: Path) -> tuple[dict[str, str], dict[str, Path]]:
    """Every stage's hash and folder ``OUT/<stage>-<hash8>``, in pipeline order."""
    hashes: dict[str, str] = {}
    for stage in STAGES:
        hashes[stage.name] = stage_hash(recipe, stage, hashes)
    return hashes, {name: out / f"{name}-{h[:8]}" for name, h in hashes.items()}


def stage_states(dirs: dict[str, Path], todo: list[str], from_stage: str | None) -> list[tuple[Stage, str, list[str]]]:
    """Per stage (pipeline order) what a run would do with it, and the inputs it lacks: ``cached`` (done),
    ``resume`` (a folder without stage.json), ``run`` (no folder yet), ``rerun`` (``--from``: its folder is
    deleted first), ``needs`` (an input is neither done nor run first) or ``skip`` (not selected, not done)."""
    rows, afresh, ready = [], False, set()
    for stage in STAGES:
        folder = dirs[stage.name]
        afresh = afresh or (stage.name in todo and stage.name == from_stage)
        missing = [n for n in stage.needs if n not in ready]
        if stage.name not in todo:
            state = "cached" if (folder / DONE).is_file() else "skip"
        elif missing:
            state = "needs"
        elif afresh:
            state = "rerun" if folder.exists() else "run"
        else:
            state = "cached" if (folder / DONE).is_file() else "resume" if folder.exists() else "run"
        if state not in ("needs", "skip"):
            ready.add(stage.name)
        rows.append((stage, state, missing))
    return rows


def dry_run(recipe_name: str, profile: str | None = None, out: str | Path | None = None,
            stages: list[str] | None = None, from_stage: str | None = None) -> list[dict]:
    """What ``run_pipeline`` would do, touching nothing: per stage its folder and :func:`stage_states`' state
    (``needs a, b`` names the missing inputs). For a recipe that changes one setting, it shows which stages it
    shares with a run already in OUT."""
    recipe = load_recipe(recipe_name, profile)
    _, dirs = stage_dirs(recipe, default_out(recipe, profile, out))
    return [{"stage": stage.name, "dir": str(dirs[stage.name]),
             "state": f"needs {', '.join(missing)}" if state == "needs" else state}
            for stage, state, missing in stage_states(dirs, plan(stages, from_stage), from_stage)]


def run_pipeline(recipe_name: str, profile: str | None = None, out: str | Path | None = None,
                 stages: list[str] | None = None, from_stage: str | None = None, progress: bool = True,
                 log=print) -> dict:
    """Run the selected stages of ``recipe_name``; returns the report dict (also written to OUT/report.json)."""
    recipe = load_recipe(recipe_name, profile)
    out = default_out(recipe, profile, out)
    out.mkdir(parents=True, exist_ok=True)
    todo = plan(stages, from_stage)
    hashes, dirs = stage_dirs(recipe, out)
    results: dict[str, dict] = {}
    for stage, state, missing in stage_states(dirs, todo, from_stage):
        done_file = dirs[stage.name] / DONE
        if state == "skip":
            continue
        if state == "needs":
            raise XMorphError(f"stage {stage.name!r} needs {missing} — run them first (drop --stages, or add them)")
        if state == "cached":
            results[stage.name] = read_record(dirs[stage.name])
            if stage.name in todo:
                log(f"cached: {stage.name} ({dirs[stage.name].name})")
            continue
        if state == "rerun":
            shutil.rmtree(dirs[stage.name])  # --from: this stage and every later one it runs start afresh
        dirs[stage.name].mkdir(parents=True, exist_ok=True)
        log(f"{'resume' if state == 'resume' else 'run'}: {stage.name}: {stage.help}")
        start = time.perf_counter()
        ctx = StageContext(recipe=recipe, out=dirs[stage.name], inputs={n: dirs[n] for n in stage.needs},
                           resume=state == "resume", progress=progress)
        figures = stage.run(ctx)
        record = {"stage": stage.name, "hash": hashes[stage.name], "seconds": round(time.perf_counter() - start, 2),
                  "figures": figures}
        write_text_atomic(done_file, json.dumps(record, indent=2, default=float))
        results[stage.name] = record
    report = {"recipe": recipe.name, "profile": profile, "task": recipe.task.name, "out": str(out),
              "stages": results, "dirs": {k: str(v) for k, v in dirs.items()}}
    write_report(report, out)
    return report
