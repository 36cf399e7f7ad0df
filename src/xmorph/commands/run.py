"""``xmorph run RECIPE``: the whole pipeline, stage by stage, cached and resumable."""

from __future__ import annotations

from rich.table import Table

from xmorph.commands.output import console, emit


def cmd_run(args) -> int:
    from xmorph.pipeline.runner import run_pipeline

    stages = [s for s in (args.stages or "").split(",") if s] or None
    report = run_pipeline(args.recipe, args.profile, args.out, stages, args.from_stage, progress=not args.json,
                          log=(lambda *_: None) if args.json else console.print)
    table = Table(title=f"{report['recipe']} → {report['out']}")
    for col in ("stage", "seconds", "figures"):
        table.add_column(col)
    for name, record in report["stages"].items():
        figures = {k: v for k, v in record.get("figures", {}).items() if not isinstance(v, dict)}
        table.add_row(name, str(record.get("seconds", "")), ", ".join(f"{k}={v}" for k, v in figures.items()))
    emit(report, args.json, table)
    if not args.json:
        console.print(f"report: {report['out']}/report.md")
    return 0


def register(sub) -> None:
    from xmorph.pipeline.stages import STAGES

    p = sub.add_parser("run", help="run a recipe's pipeline (cached by stage; a killed run resumes)")
    p.add_argument("recipe", help="recipe name or YAML path")
    p.add_argument("--profile", help="e.g. quick | full | demo (from the recipe's profiles)")
    p.add_argument("--out", help="run directory (default runs/<recipe>-<profile>)")
    p.add_argument("--stages", help=f"comma-separated subset of: {', '.join(s.name for s in STAGES if not s.optional)}; "
                   f"only when named: {', '.join(s.name for s in STAGES if s.optional)}")
    p.add_argument("--from", dest="from_stage", help="re-run this stage afresh and everything after it")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_run)
