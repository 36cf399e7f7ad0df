"""``xmorph train tracker --stage teacher --recipe R`` and ``xmorph bench env``.

:func:`add_train_tracker` and :func:`add_bench_env` are called by the ``train`` and ``bench`` groups.
"""

from __future__ import annotations

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.errors import XMorphError


def cmd_bench_env(args) -> int:
    from xmorph.track.bench import bench_env

    recipe = args.recipe or f"{args.robot}_locomotion"
    result = bench_env(recipe, robot=args.robot, num_envs=args.envs, steps=args.steps, repeats=args.repeats,
                       threads=args.threads)
    table = Table(title=f"tracking env vs raw mujoco.batch, {result['robot']}, N={result['num_envs']}, "
                        f"decimation {result['decimation']}, {result['threads']} threads")
    for col in ("measure", "value"):
        table.add_column(col, justify="right")
    table.add_row("env steps/s (random actions)", f"{result['env_steps_per_s']:,.0f}")
    table.add_row("raw mujoco.batch steps/s", f"{result['raw_steps_per_s']:,.0f}")
    table.add_row("ratio env / raw", f"{result['ratio']:.2f}")
    for k, v in result.get("breakdown_ms_per_step", {}).items():
        table.add_row(f"ms/step: {k}", f"{v:.2f}")
    emit(result, args.json, table)
    return 0


def cmd_train_tracker(args) -> int:
    from xmorph.track.config import load_track_config

    if args.stage != "teacher":
        raise XMorphError(f"--stage {args.stage}: only 'teacher' is implemented so far (student distillation is next)")
    overrides: dict = {}
    if args.envs:
        overrides.setdefault("env", {})["num_envs"] = args.envs
    if args.collectors:
        overrides.setdefault("ppo", {})["collectors"] = args.collectors
    if args.time_limit:
        overrides.setdefault("ppo", {})["time_limit_s"] = args.time_limit
    cfg = load_track_config(args.recipe, profile=args.profile, overrides=overrides or None)
    from xmorph.track.ppo import train_teacher

    out = args.out or f"runs/{cfg.robot}_teacher"
    result = train_teacher(cfg, out, iterations=args.iterations, resume=args.resume, wandb_mode=args.wandb,
                           progress=not args.json)
    if args.json:
        emit(result, True)
    else:
        console.print(f"teacher: {result['iterations']} iterations, checkpoint {result['checkpoint']}")
    return 0


def _train_tracker_args(p) -> None:
    p.add_argument("--recipe", required=True, help="recipe name (recipes/<name>.yaml) or path")
    p.add_argument("--stage", default="teacher", choices=["teacher", "student"])
    p.add_argument("--profile", default=None, help="recipe profile, e.g. quick")
    p.add_argument("--iterations", type=int, default=None)
    p.add_argument("--envs", type=int, default=None, help="override track.env.num_envs")
    p.add_argument("--collectors", type=int, default=None, help="worker processes (TorchRL multi-process collector)")
    p.add_argument("--time-limit", type=float, default=None, help="stop after this many seconds")
    p.add_argument("--out", default=None, help="run folder (default runs/<robot>_teacher)")
    p.add_argument("--resume", action="store_true", help="continue from <out>/checkpoint.pt")
    p.add_argument("--wandb", default="disabled", choices=["disabled", "offline", "online"])
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_train_tracker)


def add_train_tracker(train_subparsers) -> None:
    """Add ``tracker`` to the ``xmorph train`` sub-parsers."""
    _train_tracker_args(train_subparsers.add_parser("tracker", help="train the tracking policy (privileged PPO teacher)"))


def add_bench_env(bench_subparsers) -> None:
    p = bench_subparsers.add_parser("env", help="tracking-env steps/s vs raw mujoco.batch stepping")
    p.add_argument("--robot", default="go2")
    p.add_argument("--recipe", default=None, help="recipe (default <robot>_locomotion)")
    p.add_argument("--envs", type=int, default=256)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=0, help="mujoco.batch threads (0: all CPUs)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench_env)
