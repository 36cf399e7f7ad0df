"""``xmorph train tracker --stage teacher|student --recipe R``, ``xmorph eval tracker`` and ``xmorph bench env``.

:func:`add_train_tracker`, :func:`add_eval_tracker` and :func:`add_bench_env` are called by the ``train``,
``eval`` and ``bench`` groups.
"""

from __future__ import annotations

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.errors import XMorphError


def cmd_bench_env(args) -> int:
    from xmorph.track.bench import bench_env

    recipe = args.recipe or f"{args.robot}_locomotion"
    result = bench_env(recipe, robot=args.robot, num_envs=args.envs, steps=args.steps, repeats=args.repeats,
                       threads=args.threads, prior=args.prior)
    table = Table(title=f"tracking env vs raw mujoco.batch, {result['robot']}, N={result['num_envs']}, "
                        f"decimation {result['decimation']}, {result['threads']} threads, prior λ={result['prior']:g}")
    for col in ("measure", "value"):
        table.add_column(col, justify="right")
    table.add_row("env steps/s (random actions)", f"{result['env_steps_per_s']:,.0f}")
    table.add_row("raw mujoco.batch steps/s", f"{result['raw_steps_per_s']:,.0f}")
    table.add_row("ratio env / raw", f"{result['ratio']:.2f}")
    table.add_row("raw steps/s, same random targets", f"{result['raw_random_targets_steps_per_s']:,.0f}")
    table.add_row("ratio env / raw (same targets)", f"{result['ratio_same_targets']:.2f}")
    for k, v in result.get("breakdown_ms_per_step", {}).items():
        table.add_row(f"ms/step: {k}", f"{v:.2f}")
    emit(result, args.json, table)
    return 0


def cmd_train_tracker(args) -> int:
    from xmorph.track.config import load_track_config

    student = args.stage == "student"
    if student and not args.teacher:
        raise XMorphError("--stage student needs --teacher RUN (a teacher run folder or its checkpoint.pt)")
    overrides: dict = {}
    if args.envs:
        overrides.setdefault("env", {})["num_envs"] = args.envs
    if args.collectors:
        overrides.setdefault("ppo", {})["collectors"] = args.collectors
    if args.time_limit:
        overrides.setdefault("student" if student else "ppo", {})["time_limit_s"] = args.time_limit
    cfg = load_track_config(args.recipe, profile=args.profile, overrides=overrides or None)
    if student:
        return _train_student(cfg, args)
    from xmorph.track.ppo import train_teacher

    out = args.out or f"runs/{cfg.robot}_teacher"
    result = train_teacher(cfg, out, iterations=args.iterations, resume=args.resume, wandb_mode=args.wandb,
                           progress=not args.json)
    if args.json:
        emit(result, True)
    else:
        console.print(f"teacher: {result['iterations']} iterations, checkpoint {result['checkpoint']}")
    return 0


def _train_student(cfg, args) -> int:
    from xmorph.track.export import export_student
    from xmorph.track.student import train_student

    out = args.out or f"runs/{cfg.robot}_student"
    result = train_student(cfg, args.teacher, out, iterations=args.iterations, resume=args.resume,
                           progress=not args.json)
    result["export"] = export_student(out)
    if args.json:
        emit(result, True)
    else:
        last = result["last"]
        console.print(f"student: {result['iterations']} iterations, checkpoint {result['checkpoint']}"
                      + (f", loss {last['loss_distill']:.4g}, β {last['beta']:.2f}" if last else ""))
        console.print(f"exported: {result['export']['model']} + {result['export']['layout']}")
    return 0


def _fmt(v, nd=3) -> str:
    return "—" if v is None or (isinstance(v, float) and v != v) else f"{v:.{nd}f}"


def cmd_eval_tracker(args) -> int:
    from xmorph.metrics.tracking import TRACKING_UNITS
    from xmorph.track.evaluate import TABLE2, TABLE2_NAMES, EvalProtocol, compare_trackers, evaluate_tracker

    if bool(args.policy) == bool(args.compare):
        raise XMorphError("give --policy RUN (one tracker) or --compare RUN_UNCORRECTED RUN_CORRECTED")
    protocol = EvalProtocol(randomise=args.randomise, window_s=args.window,
                            ignore_terminations=tuple(args.ignore_termination), seed=args.seed,
                            skip_start_s=args.skip_start, skip_end_s=args.skip_end)
    common = dict(protocol=protocol, recipe=args.recipe, profile=args.profile)
    if args.compare:
        result = compare_trackers(args.compare[0], args.compare[1], args.refs, **common)
        near = [result[side]["pooled"]["near_ground_share"] for side in ("uncorrected", "corrected")]
        table = Table(title=f"Table 2 layout: {result['robot']}, {result['refs']}, DR {'on' if args.randomise else 'off'}"
                            f"{_ignoring(args)}, "
                            f"falls {result['falls']['uncorrected']} / {result['falls']['corrected']}, feet near the "
                            f"ground {_fmt(near[0], 2)} / {_fmt(near[1], 2)} (reference "
                            f"{_fmt(result['corrected']['pooled']['ref_near_ground_share'], 2)})")
        table.add_column("Tracker reference")
        for k in TABLE2:
            table.add_column(f"{TABLE2_NAMES[k]} ({TRACKING_UNITS[k]})", justify="right")
        rows = result["table"]
        table.add_row("Uncorrected refs", *[_fmt(rows[k]["uncorrected"]) for k in TABLE2])
        table.add_row("Corrected refs", *[_fmt(rows[k]["corrected"]) for k in TABLE2])
        table.add_row("Rel. improvement", *[_fmt(rows[k]["improvement_pct"], 1) + "%" for k in TABLE2])
        both = result["matched"]["table"]
        table.add_row("  frames both ran", *[_fmt(both[k]["improvement_pct"], 1) + "%" for k in TABLE2])
        table.add_row("paper (Yuna) corrected", *[_fmt(rows[k]["paper_corrected"]) for k in TABLE2])
        table.add_row("paper rel. improvement", *[_fmt(rows[k]["paper_improvement_pct"], 1) + "%" for k in TABLE2])
        table.add_row("goal met", *[("yes" if rows[k]["goal_met"] else "no") if "goal_met" in rows[k] else "" for k in TABLE2])
        emit(result, args.json, table)
        if args.joints and not args.json:
            console.print(_joint_table({side: result[side]["joints"] for side in ("uncorrected", "corrected")}))
        return 0
    result = evaluate_tracker(args.policy, args.refs, video=args.video, **common)
    table = Table(title=f"{result['kind']} {result['policy']} on {result['refs']} ({result['robot']}), "
                        f"DR {'on' if args.randomise else 'off'}{_ignoring(args)}, λ = 0: falls {result['pooled']['falls']}"
                        f"/{result['pooled']['clips']}, feet near the ground {_fmt(result['pooled']['near_ground_share'], 2)}"
                        f" (reference {_fmt(result['pooled']['ref_near_ground_share'], 2)})")
    table.add_column("clip")
    for k in TABLE2:
        table.add_column(f"{TABLE2_NAMES[k]} ({TRACKING_UNITS[k]})", justify="right")
    table.add_column("survived (s)", justify="right")
    for row in result["clips"]:
        table.add_row(row["clip"], *[_fmt(row[k]) for k in TABLE2],
                      f"{row['survived_s']:.2f}/{row['clip_s']:.2f}" + (" fell" if row["fell"] else ""))
    table.add_row("pooled", *[_fmt(result["pooled"][k]) for k in TABLE2], f"falls {result['pooled']['falls']}")
    emit(result, args.json, table)
    if args.joints and not args.json:
        console.print(_joint_table({result["kind"]: result["joints"]}))
    if not args.json and result.get("video"):
        console.print(f"video: {result['video']['out']} (worst | best, ghost = reference)")
    return 0


def _joint_table(trackers: dict[str, dict]) -> Table:
    """Per joint and tracker (``{label: result["joints"]}``): MAE and bias (mean signed error) in degrees,
    pooled over the clips; worst first (by the last tracker's MAE)."""
    table = Table(title="per joint, pooled over the clips (bias = mean q_exe − q_ref)")
    table.add_column("joint")
    for label in trackers:
        table.add_column(f"{label} MAE (deg)", justify="right")
        table.add_column(f"{label} bias (deg)", justify="right")
    last = list(trackers.values())[-1]
    for name in sorted(last, key=lambda joint: -last[joint]["mae"]):
        table.add_row(name, *[cell for joints in trackers.values()
                              for cell in (_fmt(joints[name]["mae"], 2), f"{joints[name]['bias']:+.2f}")])
    return table


def _ignoring(args) -> str:
    return f", {', '.join(args.ignore_termination)} ending nothing" if args.ignore_termination else ""


def _ignore_termination_arg(p, prefix: str = "") -> None:
    p.add_argument("--ignore-termination", action="append", default=[], metavar="TERM",
                   help=f"{prefix}a termination term that ends no episode (repeatable; root_drift: the live sim2sim "
                        "protocol, where a tracker that falls behind keeps tracking)")


def add_eval_tracker(eval_subparsers) -> None:
    """Add ``tracker`` to the ``xmorph eval`` sub-parsers (paper Table 2)."""
    p = eval_subparsers.add_parser("tracker", help="tracking quality of a tracker in MuJoCo (paper Table 2)")
    p.add_argument("--policy", default=None, help="student or teacher run folder (or its checkpoint.pt)")
    p.add_argument("--compare", nargs=2, metavar=("RUN_UNCORRECTED", "RUN_CORRECTED"), default=None,
                   help="the paper's ablation: two trackers on the same references, Table 2 layout")
    p.add_argument("--refs", default=None, help="folder of .npz reference clips, or synth:SEED (the recipe's synthesized "
                   "set drawn with another seed: clips never trained on); default: the recipe's held-out split")
    p.add_argument("--randomise", action="store_true", help="domain randomisation and observation noise on")
    p.add_argument("--video", default=None, help="write worst | best clip (executed, reference ghost) to .mp4/.gif")
    p.add_argument("--window", type=float, default=0.0,
                   help="cut every clip into episodes of this many seconds (e.g. 10), each started from its reference")
    _ignore_termination_arg(p)
    p.add_argument("--skip-start", type=float, default=0.0, help="seconds left out at the start of each clip")
    p.add_argument("--skip-end", type=float, default=0.0, help="seconds left out at the end of each clip")
    p.add_argument("--recipe", default=None, help="for a teacher run: evaluate it in this recipe's env "
                   "instead of the config its checkpoint holds (older teacher checkpoints: required)")
    p.add_argument("--profile", default=None)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--joints", action="store_true", help="also print each joint's MAE and bias (mean signed error), "
                   "pooled over the clips (`joints` in the JSON)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_eval_tracker)


def cmd_eval_ablation(args) -> int:
    from xmorph.metrics.tracking import TRACKING_UNITS
    from xmorph.track.ablation import evaluate_ablation
    from xmorph.track.evaluate import TABLE2, TABLE2_NAMES, EvalProtocol

    result = evaluate_ablation(args.folder, args.refs, EvalProtocol(
        randomise=args.randomise, window_s=args.window, ignore_terminations=tuple(args.ignore_termination)))
    near = result["feet"]["near_ground_share"]
    table = Table(title=f"Reference ablation, {result['robot']}, seeds {result['seeds']}, {result['refs']}"
                        f"{_ignoring(args)}: falls "
                        f"{result['falls']['uncorrected']} / {result['falls']['corrected']} of {result['episodes']}"
                        f"{_reasons(result['fall_reasons'])}, "
                        f"feet near the ground {_fmt(near['uncorrected'], 2)} / {_fmt(near['corrected'], 2)} "
                        f"(reference {_fmt(near['reference'], 2)})")
    both = result.get("matched", {}).get("table", {})
    for col in ("metric", "uncorrected-trained", "corrected-trained", "improvement", "per pair", "frames both ran",
                "paper", "goal"):
        table.add_column(col, justify="left" if col == "metric" else "right")
    for k in TABLE2:
        r = result["table"][k]
        table.add_row(f"{TABLE2_NAMES[k]} ({TRACKING_UNITS[k]})", _fmt(r["uncorrected"]), _fmt(r["corrected"]),
                      f"{_fmt(r['improvement_pct'], 1)} %", " / ".join(f"{x:+.1f}" for x in r["per_pair_pct"]),
                      f"{_fmt(both[k]['improvement_pct'], 1)} %" if k in both else "—",
                      f"{r['paper_improvement_pct']:.1f} %",
                      ("met" if r["goal_met"] else "not met") if "goal_met" in r else "")
    emit(result, args.json, table)
    if args.clips and not args.json:
        console.print(_ablation_clip_table(result["clips"]))
    return 0


def _reasons(by_reason: dict) -> str:
    """' (orientation 0 / 1, root_drift 8 / 6)': each termination's episodes, uncorrected / corrected-trained."""
    parts = [f"{name} {n['uncorrected']} / {n['corrected']}" for name, n in by_reason.items()]
    return f" ({', '.join(parts)})" if parts else ""


def _ablation_clip_table(rows: list[dict]) -> Table:
    """Per seed pair and clip: each side's survival (and why it stopped) and its figures, uncorrected-trained
    / corrected-trained."""
    from xmorph.track.ablation import SIDES

    table = Table(title="per clip, uncorrected-trained / corrected-trained")
    for col in ("seed", "clip", "survived (s)", "joint MAE (deg)", "yaw rate (rad/s)", "foot slip (cm/s)",
                "touching (cm/s)", "near the ground (ref)", "root speed m/s (ref)"):
        table.add_column(col, justify="left" if col == "clip" else "right")

    def both(row, key, nd):
        return " / ".join(_fmt(row[side][key], nd) for side in SIDES)

    for row in rows:
        survived = " / ".join(f"{row[side]['survived_s']:.1f}" + (f" {','.join(row[side]['fall_reasons'])}"
                              if row[side]["fell"] else "") for side in SIDES)
        table.add_row(str(row["seed"]), row["clip"], f"{survived} of {row['clip_s']:.1f}", both(row, "joint_mae", 2),
                      both(row, "yaw_rate_rmse", 3), both(row, "foot_slip", 1), both(row, "foot_slip_touching", 1),
                      f"{both(row, 'near_ground_share', 2)} ({_fmt(row['ref_near_ground_share'], 2)})",
                      f"{both(row, 'root_speed', 2)} ({_fmt(row['ref_root_speed'], 2)})")
    return table


def add_eval_ablation(eval_subparsers) -> None:
    """Add ``ablation`` to the ``xmorph eval`` sub-parsers: the pooled seed pairs of an ablation stage."""
    p = eval_subparsers.add_parser("ablation", help="pool the seed pairs of an ablation stage folder (paper Table 2)")
    p.add_argument("folder", help="the stage folder, OUT/ablation-<hash>")
    p.add_argument("--refs", default=None, help="run every pair on these references first (e.g. the raw held-out "
                   "clips: another stream); default: the pairs' own compare.json")
    p.add_argument("--randomise", action="store_true", help="with --refs: domain randomisation on")
    p.add_argument("--window", type=float, default=0.0, help="with --refs: episodes of this many seconds")
    _ignore_termination_arg(p, "with --refs: ")
    p.add_argument("--clips", action="store_true", help="also print one row per seed pair and clip: where each "
                   "teacher stopped and why, its joint MAE, yaw rate, foot slip and share of feet near the ground (the JSON "
                   "always holds them, as clips)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_eval_ablation)


def _train_tracker_args(p) -> None:
    p.add_argument("--recipe", required=True, help="recipe name (recipes/<name>.yaml) or path")
    p.add_argument("--stage", default="teacher", choices=["teacher", "student"])
    p.add_argument("--teacher", default=None, help="--stage student: the teacher run folder (or checkpoint.pt)")
    p.add_argument("--profile", default=None, help="recipe profile, e.g. quick")
    p.add_argument("--iterations", type=int, default=None)
    p.add_argument("--envs", type=int, default=None, help="override track.env.num_envs")
    p.add_argument("--collectors", type=int, default=None, help="worker processes (TorchRL multi-process collector)")
    p.add_argument("--time-limit", type=float, default=None, help="stop after this many seconds")
    p.add_argument("--out", default=None, help="run folder (default runs/<robot>_teacher or runs/<robot>_student)")
    p.add_argument("--resume", action="store_true", help="continue from <out>/checkpoint.pt")
    p.add_argument("--wandb", default="disabled", choices=["disabled", "offline", "online"])
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_train_tracker)


def add_train_tracker(train_subparsers) -> None:
    """Add ``tracker`` to the ``xmorph train`` sub-parsers."""
    _train_tracker_args(train_subparsers.add_parser(
        "tracker", help="train the tracking policy (privileged PPO teacher, or the distilled student)"))


def add_bench_env(bench_subparsers) -> None:
    p = bench_subparsers.add_parser("env", help="tracking-env steps/s vs raw mujoco.batch stepping")
    p.add_argument("--robot", default="go2")
    p.add_argument("--recipe", default=None, help="recipe (default <robot>_locomotion)")
    p.add_argument("--envs", type=int, default=256)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=0, help="mujoco.batch threads (0: all CPUs)")
    p.add_argument("--prior", type=float, default=0.0,
                   help="APEX prior λ held during the env run (0: targets q0 + s·a, as the raw random loop; "
                        "1: as training starts)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench_env)
