"""``xmorph bench fk``."""

from __future__ import annotations

import importlib

from rich.table import Table

from xmorph.commands.output import emit


def cmd_bench_fk(args) -> int:
    from xmorph.kinematics.bench import bench_fk

    result = bench_fk(args.robot, args.batch, repeats=args.repeats, threads=args.threads)
    table = Table(title=f"FK throughput, {result['robot']} ({result['frames']} frames), batch {args.batch}")
    for col in ("method", "configs/s", "ms / batch", "× mj_kinematics"):
        table.add_column(col, justify="right")
    for row in result["rows"]:
        table.add_row(row["method"], f"{row['configs_per_s']:,.0f}", f"{row['ms_per_batch']:.2f}",
                      f"{row['ratio_vs_mj_kinematics']:.2f}")
    emit(result, args.json, table)
    return 0


# (command module, function adding its `bench` subcommand), besides `fk` defined here
BENCHES = [("causal", "add_bench_causal"), ("track", "add_bench_env")]


def register(sub) -> None:
    bench = sub.add_parser("bench", help="benchmarks").add_subparsers(dest="bench_command", required=True)
    for module, function in BENCHES:
        getattr(importlib.import_module(f"xmorph.commands.{module}"), function)(bench)
    p = bench.add_parser("fk", help="batched FK throughput vs mujoco.mj_kinematics in a loop")
    p.add_argument("--robot", default="go2")
    p.add_argument("--batch", type=int, default=4096)
    p.add_argument("--repeats", type=int, default=10)
    p.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench_fk)

