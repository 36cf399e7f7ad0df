"""The run report: ``report.json`` (everything) and ``report.md`` (the paper's table layouts)."""

from __future__ import annotations

import json
from pathlib import Path

from xmorph.spec.yaml_io import write_text_atomic

TABLE1 = [("root_speed_p95", "Root speed p95 (m/s)"), ("foot_slip", "Foot slip (cm/s)"),
          ("penetration_p95", "Penetration p95 (cm)"), ("contact_height_err", "Contact height err. (cm)"),
          ("floating_err", "Floating err. (cm)"), ("joint_acc_p95", "Joint acc. p95 (rad/s²)")]


TABLE2 = [("joint_mae", "Joint MAE (deg)"), ("root_vel_rmse", "Root vel. RMSE (m/s)"), ("yaw_rate_rmse", "Yaw-rate RMSE (rad/s)"),
          ("base_height_std", "Base height std (cm)"), ("foot_slip", "Foot slip (cm/s)"), ("fall_rate", "Falls (fraction)")]


def _fmt(value) -> str:
    return "—" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)


def table1(raw: dict, corrected: dict) -> list[str]:
    """Markdown rows of the paper's Table 1: raw vs corrected and the relative change."""
    rows = ["| metric | raw | corrected | change |", "|---|---|---|---|"]
    for key, label in TABLE1:
        a, b = raw.get(key), corrected.get(key)
        change = f"{100 * (b - a) / a:+.1f}%" if isinstance(a, float) and isinstance(b, float) and a else "—"
        rows.append(f"| {label} | {_fmt(a)} | {_fmt(b)} | {change} |")
    return rows


def write_report(report: dict, out: Path) -> None:
    lines = [f"# xmorph run: {report['recipe']} (task {report['task']}, profile {report['profile'] or 'default'})", "",
             "| stage | seconds | figures |", "|---|---|---|"]
    for name, record in report["stages"].items():
        figures = {k: v for k, v in record.get("figures", {}).items() if not isinstance(v, dict)}
        lines.append(f"| {name} | {record.get('seconds', '—')} | "
                     + ", ".join(f"{k}={_fmt(v)}" for k, v in figures.items()) + " |")
    evaluation = report["stages"].get("evaluate", {}).get("figures", {})
    if evaluation:
        lines += ["", "## Reference quality (paper Table 1 layout)", ""]
        lines += table1(evaluation["reference_raw"], evaluation["reference_corrected"])
    tracking = report["stages"].get("evaluate_tracker", {}).get("figures", {})
    if tracking:
        lines += ["", "## Tracking quality of the student (paper Table 2 layout)", "",
                  "| metric | randomisation off | randomisation on |", "|---|---|---|"]
        for key, label in TABLE2:
            lines.append(f"| {label} | {_fmt(tracking['tracking'].get(key))} | "
                         f"{_fmt(tracking['tracking_randomised'].get(key))} |")
    write_text_atomic(out / "report.md", "\n".join(lines) + "\n")
    write_text_atomic(out / "report.json", json.dumps(report, indent=2, default=float))
