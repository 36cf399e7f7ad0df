"""``xmorph train task`` (a downstream task with / without the motion prior) and ``xmorph eval task``."""

from __future__ import annotations

import math
from pathlib import Path

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.downstream import PRIORS


def add_train_task(train_subparsers) -> None:
    """Add ``task`` to the ``xmorph train`` sub-parsers."""
    p = train_subparsers.add_parser("task", help="learn a downstream task (door, box) with or without the motion prior")
    p.add_argument("--recipe", required=True, help="a recipe with a downstream: section (yuna_door, go2_push)")
    p.add_argument("--profile", default=None)
    p.add_argument("--prior", nargs="+", choices=PRIORS, default=["none"],
                   help="variants, run one after another: none (from scratch), action (APEX decaying action "
                        "prior), shaping (fading tracking reward), warmstart (the reference tracker's weights)")
    p.add_argument("--seeds", type=int, default=None, help="seeds 0..N-1 (default downstream.train.seeds)")
    p.add_argument("--iterations", type=int, default=None, help="PPO iterations per run (default downstream.train)")
    p.add_argument("--tracker", default=None, help="warmstart: a tracker run dir (default: train one into OUT/tracker)")
    p.add_argument("--out", default=None, help="default runs/<recipe>_task")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_train_task)


def add_eval_task(eval_subparsers) -> None:
    """Add ``task`` to the ``xmorph eval`` sub-parsers."""
    p = eval_subparsers.add_parser("task", help="success rate / return vs env steps per prior variant, over seeds")
    p.add_argument("root", help="a `xmorph train task --out` folder (<prior>/seed<k>/)")
    p.add_argument("--plot", default=None, help="learning curves (.png; default ROOT/curves.png)")
    p.add_argument("--video", default=None, help="a folder: one GIF of a successful episode per variant")
    p.add_argument("--reevaluate", action="store_true",
                   help="evaluate every run's final checkpoint again (current success definition) and update run.json")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_eval_task)


def cmd_train_task(args) -> int:
    from xmorph.downstream.config import load_downstream
    from xmorph.downstream.train import train_variant

    task, recipe = load_downstream(args.recipe, args.profile)
    out = Path(args.out or f"runs/{recipe.name}_task")
    seeds = args.seeds if args.seeds is not None else task.train.seeds
    records = []
    for prior in args.prior:
        for seed in range(seeds):
            run = out / prior / f"seed{seed}"
            console.print(f"train task {recipe.name}: prior {prior}, seed {seed} → {run}")
            rec = train_variant(args.recipe, args.profile, prior, seed, run, iterations=args.iterations,
                                tracker=args.tracker, resume=args.resume, progress=not args.json, log=console.print)
            records.append(rec)
            ev = rec["eval"]
            console.print(f"  eval: success {ev['success_rate']:.2f}, task return {ev['task_return']:.2f}, "
                          f"fell {ev['fell']:.2f}")
    emit({"out": str(out), "runs": records}, args.json)
    return 0


def cmd_eval_task(args) -> int:
    from xmorph.downstream.report import load_runs, plot_curves, render_success, summarise

    runs = load_runs(args.root)
    if args.reevaluate:
        reevaluate(runs)
    variants = summarise(runs)
    plot = Path(args.plot or Path(args.root) / "curves.png")
    first = next(iter(runs.values()))[0]
    plot_curves(variants, plot, title=f"{first['recipe']} ({first['reference']})")
    videos = {}
    if args.video:
        Path(args.video).mkdir(parents=True, exist_ok=True)
        for prior, recs in runs.items():
            best = max(recs, key=lambda r: r["eval"]["success_rate"])
            videos[prior] = render_success(best["recipe"], best["profile"], best["dir"],
                                           Path(args.video) / f"{prior}.gif") | {"run": best["dir"]}
    table = Table(title=f"{first['recipe']}: final policy (λ = 0, mean action) and training, mean ± 95 % CI over seeds")
    for col in ("prior", "seeds", "env steps", "eval success", "eval fell", "eval steps to goal", "eval task return",
                "first success (steps)", "first success λ=0 (steps)"):
        table.add_column(col, justify="right")
    for prior, v in variants.items():
        table.add_row(prior, str(len(v["seeds"])), f"{v['env_steps']:,}", _pm(v["eval_success"], v["eval_success_ci95"]),
                      _pm(v["eval_fell"], v["eval_fell_ci95"]), _pm(v["eval_steps_to_goal"], v["eval_steps_to_goal_ci95"], 1),
                      _pm(v["eval_return"], v["eval_return_ci95"]),
                      _pm(v["first_success_steps"], v["first_success_ci95"], 0) + f" ({v['seeds_with_success']}/"
                      f"{len(v['seeds'])})",
                      _pm(v["first_success_unassisted_steps"], v["first_success_unassisted_ci95"], 0)
                      + f" ({v['seeds_with_unassisted_success']}/{len(v['seeds'])})")
    payload = {"root": str(args.root), "plot": str(plot), "variants": variants, "videos": videos}
    emit(payload, args.json, table)
    if not args.json:
        console.print(f"curves: {plot}" + "".join(f"\nvideo {k}: {v.get('video')}" for k, v in videos.items()))
    return 0


def reevaluate(runs: dict) -> None:
    """Evaluate each run's final checkpoint again (same seed as at training) and rewrite its run.json."""
    from xmorph.downstream.train import evaluate_run, write_json

    for recs in runs.values():
        for rec in recs:
            rec["eval"] = evaluate_run(rec["recipe"], rec["profile"], Path(rec["dir"]) / "checkpoint.pt",
                                       seed=1000 + rec["seed"])
            write_json(Path(rec["dir"]) / "run.json", {k: v for k, v in rec.items() if k not in ("history", "dir")})


def _pm(mean: float, half: float, digits: int = 2) -> str:
    if math.isnan(mean):
        return "—"
    s = f"{mean:,.{digits}f}"
    return s + (f" ± {half:,.{digits}f}" if not math.isnan(half) else "")
