"""``xmorph spec check|init|info|show``."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

from xmorph.commands.output import console, emit
from xmorph.errors import XMorphError


def cmd_spec_check(args) -> int:
    from xmorph.spec.check import check_files

    results = check_files(args.paths)
    failed = [r for r in results if not r["ok"]]
    if args.json:
        emit({"files": results, "ok": not failed}, True)
    else:
        for r in results:
            mark = "[green]ok[/green]" if r["ok"] else "[red]error[/red]"
            console.print(f"{mark}  {r['kind']:<6} {r['file']}")
            for e in r["errors"]:
                console.print(f"       [red]{e}[/red]", highlight=False)
            for w in r["warnings"]:
                console.print(f"       [yellow]warning:[/yellow] {w}", highlight=False)
        console.print(f"{len(results) - len(failed)} of {len(results)} spec files valid")
    return 1 if failed else 0


def cmd_spec_init(args) -> int:
    from xmorph.spec.bootstrap import bootstrap_robot_yaml
    from xmorph.spec.yaml_io import write_text_atomic

    out = Path(args.out or f"specs/robots/{args.name}.yaml")
    if out.exists() and not args.force:
        raise XMorphError(f"{out} exists: pass --force to overwrite it, or --out another path")
    write_text_atomic(out, bootstrap_robot_yaml(args.mjcf, args.name, out))
    console.print(f"wrote {out}: review parts, feet and gains, then run `xmorph spec check {out}`")
    return 0


def cmd_spec_info(args) -> int:
    from xmorph.spec import load_robot

    spec = load_robot(args.robot)
    info = spec.summary()
    table = Table(title=f"{spec.name}: {spec.num_joints} joints, {info['total_mass_kg']:.3f} kg, "
                        f"standing height {spec.nominal_base_height:.4f} m, dt {spec.sim_dt} × {spec.decimation}")
    for col in ("joint", "part", "lower", "upper", "default", "kp", "kd", "effort"):
        table.add_column(col, justify="left" if col in ("joint", "part") else "right")
    part_of = {j: p for p, js in spec.parts.items() for j in js}
    for j in info["joints"]:
        table.add_row(j["name"], part_of.get(j["name"], "—"), f"{j['lower']:.4f}", f"{j['upper']:.4f}",
                      f"{j['default']:.4f}", f"{j['kp']:g}", f"{j['kd']:g}", f"{j['effort_limit']:g}")
    emit(info, args.json, table)
    if not args.json:
        console.print(f"feet: {', '.join(spec.feet) or '—'}")
        console.print("end-effectors: " + (", ".join(f"{k} → {v}" for k, v in spec.end_effectors.items()) or "—"))
        for w in spec.warnings:
            console.print(f"[yellow]warning:[/yellow] {w}")
    return 0


def cmd_spec_show(args) -> int:
    from xmorph.spec import available, load_robot, load_task
    from xmorph.viz import render_robot, render_task, save_png

    name = args.name
    is_task = name in available("tasks") or (name.endswith(".yaml") and "/tasks/" in str(Path(name).resolve()))
    if is_task:
        image = render_task(load_task(name), args.width, args.height)
    else:
        image = render_robot(load_robot(name), width=args.width, height=args.height)
    save_png(image, args.out)
    console.print(f"wrote {args.out} ({image.shape[1]}×{image.shape[0]})")
    return 0


def register(sub) -> None:
    spec = sub.add_parser("spec", help="robot and task specs").add_subparsers(dest="spec_command", required=True)
    p = spec.add_parser("check", help="validate robot/task YAML files (exit 1 if any is invalid)")
    p.add_argument("paths", nargs="+", help="YAML files or folders (searched recursively)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_spec_check)
    p = spec.add_parser("init", help="bootstrap a robot YAML from an MJCF file")
    p.add_argument("--mjcf", required=True)
    p.add_argument("--name", required=True)
    p.add_argument("--out", help="output YAML (default specs/robots/NAME.yaml)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_spec_init)
    p = spec.add_parser("info", help="joints, limits, parts, feet, end-effectors, mass")
    p.add_argument("robot", help="robot name or YAML path")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_spec_info)
    p = spec.add_parser("show", help="render a robot (parts coloured) or a task (source | target) to PNG")
    p.add_argument("name", help="robot or task name, or YAML path")
    p.add_argument("--out", required=True)
    p.add_argument("--width", type=int, default=480)
    p.add_argument("--height", type=int, default=480)
    p.set_defaults(func=cmd_spec_show)

