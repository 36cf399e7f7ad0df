"""``xmorph metrics reference|tracking``: the paper's Table-1 and Table-2 metrics of xmorph ``.npz`` clips.

Every threshold of :class:`~xmorph.metrics.ReferenceMetricParams` / :class:`~xmorph.metrics.TrackingMetricParams`
is a flag named after its field (``contact_height`` → ``--contact-height``), in the field's SI unit.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import asdict, fields

from rich import box
from rich.table import Table

from xmorph.commands.output import console, emit

REFERENCE_COLUMNS = [("root_speed_p95", "root p95", "{:.3f}"), ("foot_slip", "slip", "{:.2f}"),
                     ("penetration_p95", "pen. p95", "{:.2f}"), ("contact_height_err", "cont. h.", "{:.2f}"),
                     ("floating_err", "float.", "{:.2f}"), ("joint_acc_p95", "q̈ p95", "{:.1f}")]
TRACKING_ROWS = [("joint_mae", "joint MAE"), ("root_vel_rmse", "root vel. RMSE"), ("yaw_rate_rmse", "yaw-rate RMSE"),
                 ("base_height_std", "base height std. (of z_exe − z_ref)"), ("foot_slip", "foot slip mean (executed)"),
                 ("base_height_err_mean", "base height error, mean"),
                 ("base_height_std_executed", "base height std. of the executed clip")]


def _add_param_flags(parser: argparse.ArgumentParser, params_cls) -> None:
    """One flag per dataclass field of ``params_cls``, default None (= the dataclass default)."""
    group = parser.add_argument_group("thresholds (SI units; defaults in docs/metrics.md)")
    for f in fields(params_cls):
        flag = "--" + f.name.replace("_", "-")
        default = f"default {f.default}"
        if isinstance(f.default, bool):
            group.add_argument(flag, action=argparse.BooleanOptionalAction, default=None,
                               help=f"{f.metadata['help']} ({default})")
        else:
            group.add_argument(flag, type=float, default=None, metavar="X", help=f"{f.metadata['help']} ({default})")


def _params_from_args(params_cls, args):
    given = {f.name: getattr(args, f.name) for f in fields(params_cls) if getattr(args, f.name) is not None}
    return params_cls(**given)


def _json_safe(value):
    """NaN (an empty set, e.g. no foot in contact) → null, recursively."""
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def _fmt(value, pattern: str = "{:.3f}") -> str:
    return "—" if isinstance(value, float) and math.isnan(value) else pattern.format(value)


def cmd_metrics_reference(args) -> int:
    from xmorph.metrics import REFERENCE_UNITS, ReferenceMetricParams, ReferenceSamples, reference_samples
    from xmorph.metrics.common import resolve_foot_offsets
    from xmorph.metrics.reference import summarise_reference
    from xmorph.motion import MotionClip
    from xmorph.spec import load_robot

    params = _params_from_args(ReferenceMetricParams, args)
    rows, samples, offsets = [], [], {}
    for path in args.clips:
        clip = MotionClip.load(path)
        spec = load_robot(args.robot or clip.robot)
        part = reference_samples(clip, spec, params)
        samples.append(part)
        offsets[spec.name] = dict(zip(spec.feet, resolve_foot_offsets(spec, params).tolist()))
        rows.append({"file": str(path), "name": clip.name, "robot": spec.name, "fps": clip.fps,
                     **summarise_reference(part)})
    aggregate = summarise_reference(ReferenceSamples.pool(samples))
    payload = {"units": REFERENCE_UNITS, "params": asdict(params), "foot_offsets_m": offsets, "clips": rows,
               "aggregate": aggregate}

    robots = sorted({row["robot"] for row in rows})
    table = Table(title=f"reference quality (paper Table 1), {', '.join(robots)}",
                  caption="slip: near-ground feet; cont. h.: contact height error; float.: floating error; q̈: joint "
                          "acceleration" + ("; all: the clips pooled frame by frame" if len(rows) > 1 else ""),
                  box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False, collapse_padding=True)
    table.add_column("clip", justify="left", no_wrap=True)
    if len(robots) > 1:
        table.add_column("robot", justify="left")
    table.add_column("frames", justify="right", no_wrap=True)
    for key, label, _ in REFERENCE_COLUMNS:
        table.add_column(f"{label}\n{REFERENCE_UNITS[key].replace('^2', '²')}", justify="right", no_wrap=True)
    for row in rows + ([{"name": "all", "robot": "", **aggregate}] if len(rows) > 1 else []):
        table.add_row(row["name"] or row.get("file", ""), *([row["robot"]] if len(robots) > 1 else []),
                      str(row["frames"]), *[_fmt(row[key], pattern) for key, _, pattern in REFERENCE_COLUMNS])
    emit(_json_safe(payload), args.json, table)
    if not args.json:
        p = params
        console.print(f"near ground: h ≤ {p.near_ground_height:g} m; in contact: h ≤ {p.contact_height:g} m and "
                      f"horizontal speed ≤ {p.contact_speed:g} m/s; ground z = {p.ground_height:g} m", highlight=False)
        for robot, feet in offsets.items():
            console.print(f"{robot} foot points above the sole (m): "
                          + ", ".join(f"{f} {o:g}" for f, o in feet.items()), highlight=False)
    return 0


def cmd_metrics_tracking(args) -> int:
    from xmorph.metrics import TRACKING_UNITS, TrackingMetricParams, tracking_metrics
    from xmorph.motion import MotionClip
    from xmorph.spec import load_robot

    params = _params_from_args(TrackingMetricParams, args)
    reference, executed = MotionClip.load(args.reference), MotionClip.load(args.executed)
    spec = load_robot(args.robot or reference.robot)
    metrics = tracking_metrics(reference, executed, spec, params)
    payload = {"units": TRACKING_UNITS, "params": asdict(params), "reference": str(args.reference),
               "executed": str(args.executed), "robot": spec.name, **metrics}
    table = Table(title=f"tracking quality (paper Table 2): {spec.name}, {metrics['frames']} frames",
                  box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False)
    for col in ("metric", "value", "unit"):
        table.add_column(col, justify="right" if col == "value" else "left")
    for key, label in TRACKING_ROWS:
        table.add_row(label, _fmt(metrics[key]), TRACKING_UNITS[key])
    emit(_json_safe(payload), args.json, table)
    return 0


def register(sub) -> None:
    from xmorph.metrics import ReferenceMetricParams, TrackingMetricParams

    metrics = sub.add_parser("metrics", help="reference and tracking quality of motion clips (paper Tables 1 and 2)")
    metrics = metrics.add_subparsers(dest="metrics_command", required=True)
    p = metrics.add_parser("reference", help="reference quality of clips from FK foot positions (paper Table 1)")
    p.add_argument("clips", nargs="+", metavar="CLIP", help="xmorph .npz clips")
    p.add_argument("--robot", help="robot name or YAML (default: each clip's own robot)")
    p.add_argument("--json", action="store_true")
    _add_param_flags(p, ReferenceMetricParams)
    p.set_defaults(func=cmd_metrics_reference)
    p = metrics.add_parser("tracking", help="tracking quality of an executed clip against its reference (paper Table 2)")
    p.add_argument("--reference", required=True, metavar="CLIP", help="the reference .npz clip")
    p.add_argument("--executed", required=True, metavar="CLIP", help="the executed .npz clip (same robot, length, fps)")
    p.add_argument("--robot", help="robot name or YAML (default: the reference clip's robot)")
    p.add_argument("--json", action="store_true")
    _add_param_flags(p, TrackingMetricParams)
    p.set_defaults(func=cmd_metrics_tracking)
