"""``xmorph run RECIPE``: the whole pipeline, stage by stage, cached and resumable."""

from __future__ import annotations

from rich.table import Table

from xmorph.commands.output import console, emit


def cmd_run(args) -> int:
    from xmorph.pipeline.runner import run_pipeline

    stages = [s for s in (args.stages or "").split(",") if s] or None
    if args.dry_run:
        return _dry_run(args, stages)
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


def _dry_run(args, stages) -> int:
    from xmorph.pipeline.runner import dry_run

    rows = dry_run(args.recipe, args.profile, args.out, stages, args.from_stage)
    table = Table(title=f"xmorph run {args.recipe} (dry run: nothing runs)")
    for col in ("stage", "state", "folder"):
        table.add_column(col)
    for row in rows:
        table.add_row(row["stage"], row["state"], row["dir"])
    emit({"recipe": args.recipe, "profile": args.profile, "stages": rows}, args.json, table)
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
    p.add_argument("--dry-run", action="store_true",
                   help="print each stage's folder and whether it would be cached, resumed, run or rerun; run nothing")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_run)
