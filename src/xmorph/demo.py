"""``xmorph demo`` (``make demo``): the embedded default job, no downloads.

1. Specs: for every shipped robot validate the spec, check FK against MuJoCo, hold the standing pose
   for 2 s in simulation and render it; for every shipped task validate and render source | target.
2. Pipeline: ``xmorph run go2_locomotion --profile demo`` — synthesized G1 and Go2 libraries →
   retargeter → corrector → causal retargeter → PPO teacher → student → Table 1, the causal retargeter's
   streamed errors and Table 2 on the held-out G1 clips, the stages' quick presets cut down to ≤ 20 minutes
   on a 2-core CPU (cached: a second run takes seconds). ``--profile smoke`` makes every stage tiny instead.
   The run's report renders a held-out clip as G1 source | raw Go2 reference | corrected reference, and the
   student tracking its worst | best held-out clip in MuJoCo with the reference as a ghost.
Writes ``OUT/<name>.png``, ``OUT/run/`` (report.md, report/ videos and curves) and ``OUT/summary.json``;
exit 1 if any check fails. ``--specs-only`` stops after step 1.
"""

from __future__ import annotations

import json
from pathlib import Path

from rich.console import Console
from rich.table import Table
from tqdm import tqdm

from xmorph.errors import SpecError
from xmorph.spec import available, load_robot, load_task
from xmorph.spec.paths import SHIPPED_SPECS
from xmorph.spec.yaml_io import write_text_atomic

FK_TOLERANCE_M = 1e-5
HEIGHT_TOLERANCE_M = 0.03


def _robot_row(name: str, out: Path) -> dict:
    from xmorph.kinematics.validate import fk_max_error
    from xmorph.sim.checks import hold_default_pose
    from xmorph.viz import render_robot, save_png

    spec = load_robot(name)
    stand = hold_default_pose(spec, seconds=2.0)
    fk_err = fk_max_error(spec, n=20)
    save_png(render_robot(spec), out / f"{name}.png")
    ok = fk_err <= FK_TOLERANCE_M and stand["final_tilt_deg"] < 10 and (
        spec.fixed_base or stand["max_height_error_m"] <= HEIGHT_TOLERANCE_M)
    return {"name": name, "joints": spec.num_joints, "mass_kg": spec.total_mass, "fk_error_m": fk_err, **stand,
            "image": str(out / f"{name}.png"), "ok": ok}


def run_pipeline_demo(out: Path, console: Console, quiet: bool, profile: str = "demo") -> dict:
    """Step 2: the pipeline; its report renders the videos (source | raw | corrected, and the tracked clips)."""
    from xmorph.pipeline.runner import run_pipeline

    report = run_pipeline("go2_locomotion", profile, out / "run", progress=not quiet,
                          log=(lambda *_: None) if quiet else console.print)
    run, media = out / "run", report["media"]
    evaluation, tracking = report["stages"]["evaluate"]["figures"], report["stages"]["evaluate_tracker"]["figures"]
    return {"report": str(run / "report.md"),
            "videos": [str(run / v) for v in (media["reference_video"], media["tracked_video"]) if v],
            "held_out_clips": evaluation["held_out_clips"], "reference_raw": evaluation["reference_raw"],
            "reference_corrected": evaluation["reference_corrected"], "tracking": tracking["tracking"],
            "causal_streamed": report["stages"]["evaluate_causal"]["figures"]["streamed"],
            "stages": list(report["stages"])}


def _headline_table(pipeline: dict) -> Table:
    """Held-out figures of the run: Table 1 (raw → corrected references) and Table 2 (the student's tracking)."""
    table = Table(title=f"held-out G1 clips ({len(pipeline['held_out_clips'])}) → Go2")
    for col in ("metric", "raw", "corrected"):
        table.add_column(col, justify="right")
    from xmorph.metrics import REFERENCE_UNITS, TRACKING_UNITS

    raw, fixed = pipeline["reference_raw"], pipeline["reference_corrected"]
    for key, unit in REFERENCE_UNITS.items():
        table.add_row(f"{key} ({unit})", f"{raw[key]:.3g}", f"{fixed[key]:.3g}")
    tracked = pipeline["tracking"]
    for key, unit in TRACKING_UNITS.items():
        if key in tracked:
            table.add_row(f"student tracking {key} ({unit})", "", f"{tracked[key]:.3g}")
    table.add_row("student falls / clips", "", f"{tracked.get('falls', '?')} / {tracked.get('clips', '?')}")
    from xmorph.pipeline.report import STREAM_ERRORS

    for key, label in STREAM_ERRORS:
        table.add_row(f"causal stream vs corrected: {label}", "", f"{pipeline['causal_streamed'][key]:.3g}")
    return table


def run_demo(out: Path, as_json: bool = False, console: Console | None = None, specs_only: bool = False,
             profile: str = "demo") -> int:
    from xmorph.viz import render_task, save_png

    console = console or Console()
    out.mkdir(parents=True, exist_ok=True)
    robots = [p.stem for p in sorted((SHIPPED_SPECS / "robots").glob("*.yaml"))]
    tasks = [p.stem for p in sorted((SHIPPED_SPECS / "tasks").glob("*.yaml"))]
    rows, task_rows = [], []
    for name in tqdm(robots, desc="robots", disable=as_json):
        rows.append(_robot_row(name, out))
    for name in tqdm(tasks, desc="tasks", disable=as_json):
        try:
            task = load_task(name)
            save_png(render_task(task), out / f"{name}.png")
            task_rows.append({"name": name, "source": task.source.name, "target": task.target.name,
                              "family": task.family, "groups": len(task.correspondences), "ok": True,
                              "image": str(out / f"{name}.png")})
        except SpecError as exc:
            task_rows.append({"name": name, "ok": False, "error": str(exc)})
    summary = {"robots": rows, "tasks": task_rows, "ok": all(r["ok"] for r in rows + task_rows),
               "available_robots": available("robots")}
    if not specs_only:
        summary["pipeline"] = run_pipeline_demo(out, console, quiet=as_json, profile=profile)
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=2, default=float))
    if as_json:
        print(json.dumps(summary, indent=2, default=float))
    else:
        table = Table(title="xmorph demo: shipped robots")
        for col in ("robot", "joints", "mass kg", "FK err m", "stand Δz cm", "tilt °", "ok"):
            table.add_column(col, justify="right")
        for r in rows:
            table.add_row(r["name"], str(r["joints"]), f"{r['mass_kg']:.2f}", f"{r['fk_error_m']:.1e}",
                          f"{100 * r['max_height_error_m']:.2f}", f"{r['final_tilt_deg']:.2f}", "✓" if r["ok"] else "✗")
        console.print(table)
        table = Table(title="shipped tasks (retargeting specs)")
        for col in ("task", "source → target", "family", "groups", "ok"):
            table.add_column(col)
        for r in task_rows:
            table.add_row(r["name"], f"{r.get('source', '?')} → {r.get('target', '?')}", r.get("family", "?"),
                          str(r.get("groups", "?")), "✓" if r["ok"] else f"✗ {r.get('error', '')}")
        console.print(table)
        if "pipeline" in summary:
            console.print(_headline_table(summary["pipeline"]))
            console.print(f"pipeline report: {summary['pipeline']['report']}; videos: "
                          + ", ".join(summary["pipeline"]["videos"]))
        console.print(f"pictures and summary.json in {out}/")
    return 0 if summary["ok"] else 1
