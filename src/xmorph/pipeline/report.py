"""The run report: ``report.json`` (everything) and ``report.md`` (the paper's table layouts, learning curves,
videos).

Media go to ``OUT/report/`` and are linked from ``report.md`` by relative paths: one PNG of learning curves per
training stage (from its ``metrics.jsonl`` / ``history.jsonl``, :func:`xmorph.viz.plot.plot_curves`) and a
video of one held-out clip, G1 source | raw reference | corrected reference (:func:`xmorph.viz.video.render_clips`,
the first :data:`VIDEO_SECONDS` s). The tracked video is the ``evaluate_tracker`` stage's own. Each file is
rebuilt only when the stage output it shows is newer, so a cached re-run costs nothing; files of older runs
are removed. A medium that cannot be built is named in the report with the reason.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from xmorph.spec.yaml_io import write_text_atomic

MEDIA = "report"          # folder under OUT
VIDEO_SECONDS = 4.0       # length of the source | raw | corrected video (s)
VIDEO_SIZE = (240, 180)   # pixels per panel
VIDEO_FPS = 10.0          # frames/s (a third of the clips' rate: a third of the rendering time)
CURVE_DPI = 80
# training stage → (metrics file in its directory, x key, the curves to draw, in order)
CURVES = {
    "retarget_train": ("metrics.jsonl", "step", ["loss_total", "val_total", "loss_rec", "loss_retar_vel", "corr_vx",
                                                 "corr_yaw"]),
    "correct_train": ("metrics.jsonl", "epoch", ["train", "val"]),
    "causal_train": ("metrics.jsonl", "step", ["loss", "val.joint_mae_deg", "val.root_vel_rmse", "val.yaw_rate_rmse"]),
    "track_teacher": ("history.jsonl", "iteration", ["reward_per_step", "episode_return", "survival", "joint_err_deg",
                                                     "vel_err", "prior"]),
    "track_student": ("history.jsonl", "iteration", ["loss_distill", "onpolicy_action_mse", "beta", "survival",
                                                     "joint_err_deg", "vel_err"]),
}

TABLE1 = [("root_speed_p95", "Root speed p95 (m/s)"), ("foot_slip", "Foot slip (cm/s)"),
          ("penetration_p95", "Penetration p95 (cm)"), ("contact_height_err", "Contact height err. (cm)"),
          ("floating_err", "Floating err. (cm)"), ("joint_acc_p95", "Joint acc. p95 (rad/s²)"),
          ("airborne_fraction", "Frames with every foot up (share; extra: a walk that hovers)"),
          ("unbalanced_fraction", "Still frames off balance (share; extra: CoM outside the feet down)")]

STREAM_ERRORS = [("joint_mae_deg", "Joint MAE (deg)"), ("root_vel_rmse", "Root vel. RMSE (m/s)"),
                 ("yaw_rate_rmse", "Yaw-rate RMSE (rad/s)"), ("root_height_rmse_cm", "Root height RMSE (cm)")]
STREAM_FEET = [("near_ground_fraction", "feet near the floor (share)"), ("penetration_p95", "penetration p95 (cm)"),
               ("floating_err", "floating err. (cm)")]

TABLE2 = [("joint_mae", "Joint MAE (deg)"), ("root_vel_rmse", "Root vel. RMSE (m/s)"), ("yaw_rate_rmse", "Yaw-rate RMSE (rad/s)"),
          ("base_height_std", "Base height std (cm)"), ("foot_slip", "Foot slip (cm/s)"), ("fall_rate", "Falls (fraction)")]


def ablation_table(pooled: dict) -> list[str]:
    """Markdown rows of the pooled reference ablation (:func:`xmorph.track.ablation.pool_pairs`)."""
    rows = ["| metric | uncorrected-trained | corrected-trained | improvement | per pair (mean ± 95 %) | "
            "improvement, frames both ran | paper | goal |",
            "|---|---|---|---|---|---|---|---|"]
    both = pooled.get("matched", {}).get("table", {})
    for key, label in TABLE2:
        if key not in pooled["table"]:
            continue
        r = pooled["table"][key]
        half = f" ± {r['per_pair_ci95_pct']:.1f}" if math.isfinite(r["per_pair_ci95_pct"]) else ""
        pair = f"{r['per_pair_mean_pct']:+.1f}{half} %"
        matched = f"{both[key]['improvement_pct']:+.1f} %" if key in both else "—"
        goal = ("met" if r["goal_met"] else "not met") if "goal_met" in r else ""
        rows.append(f"| {label} | {_fmt(r['uncorrected'])} | {_fmt(r['corrected'])} | {r['improvement_pct']:+.1f} % | "
                    f"{pair} | {matched} | {r['paper_improvement_pct']:+.1f} % | {goal} |")
    falls = pooled["falls"]
    rows.append(f"| Falls (of {pooled['episodes']}) | {falls['uncorrected']} | {falls['corrected']} | | | | | |")
    for reason, n in pooled.get("fall_reasons", {}).items():     # ablation.json files written before it lack it
        rows.append(f"| &nbsp;&nbsp;ended by {reason} | {n['uncorrected']} | {n['corrected']} | | | | | |")
    if "feet" in pooled:
        near, soft = pooled["feet"]["near_ground_share"], pooled["feet"]["foot_slip_soft"]
        rows.append(f"| Feet near the ground (share; reference {_fmt(near['reference'])}) | {_fmt(near['uncorrected'])} | "
                    f"{_fmt(near['corrected'])} | | | | | |")
        rows.append(f"| Foot slip, the authors' soft contact weight (cm/s) | {_fmt(soft['uncorrected'])} | "
                    f"{_fmt(soft['corrected'])} | | | | | |")
    return rows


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


def causal_tables(figures: dict) -> list[str]:
    """The evaluate_causal stage's pooled errors and the feet of the stream and of its references (markdown)."""
    streamed, feet = figures["streamed"], figures["feet"]
    lines = ["| metric | streamed |", "|---|---|"]
    lines += [f"| {label} | {_fmt(streamed[key])} |" for key, label in STREAM_ERRORS]
    lines += ["", "| feet (Table 1) | " + " | ".join(label for _, label in STREAM_FEET) + " |",
              "|---|" + "---|" * len(STREAM_FEET)]
    for side, name in (("streamed", "streamed"), ("reference", "corrected reference")):
        lines.append(f"| {name} | " + " | ".join(_fmt(feet[side][key]) for key, _ in STREAM_FEET) + " |")
    return lines


def _rows(path: Path) -> list[dict]:
    """The JSON lines of ``path``, nested mappings flattened to dotted keys (``val.joint_mae_deg``)."""
    def flat(row: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in row.items():
            out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
        return out

    return [flat(json.loads(line)) for line in path.read_text().splitlines() if line.strip()]


def _stale(target: Path, source: Path) -> bool:
    return not target.is_file() or target.stat().st_mtime < source.stat().st_mtime


def learning_curves(report: dict, out: Path) -> tuple[dict[str, str], dict[str, str]]:
    """({stage: PNG path relative to ``out``}, {stage: why there is none}) for every done training stage."""
    from xmorph.viz.plot import plot_curves

    made, missing = {}, {}
    for stage, (name, x, keys) in CURVES.items():
        if stage not in report["stages"]:
            continue
        metrics = Path(report["dirs"][stage]) / name
        if not metrics.is_file():
            missing[stage] = f"no {name}"
            continue
        png = out / MEDIA / f"{Path(report['dirs'][stage]).name}.png"
        try:
            if _stale(png, metrics):
                plot_curves(_rows(metrics), x, keys, png, title=f"{stage} ({report['recipe']})", dpi=CURVE_DPI)
            made[stage] = png.relative_to(out).as_posix()
        except ValueError as exc:  # a run too short to log a row
            missing[stage] = str(exc)
    return made, missing


def reference_video(report: dict, out: Path) -> tuple[str | None, str]:
    """(video path relative to ``out`` or None, clip name or why there is none): source | raw | corrected."""
    from xmorph.errors import XMorphError
    from xmorph.motion.clip import MotionClip
    from xmorph.viz.video import render_clips

    if not {"retarget", "correct"} <= set(report["stages"]):
        return None, "the retarget and correct stages have not run"
    retarget, correct = Path(report["dirs"]["retarget"]), Path(report["dirs"]["correct"])
    names = sorted(p.stem for p in (correct / "corrected").glob("*.npz"))
    split = Path(report["dirs"].get("library", "")) / "split.json"
    held = json.loads(split.read_text()).get("held_out", []) if split.is_file() else []
    name = next((n for n in names if n in held), None)
    if name is None:
        return None, "no held-out corrected clip (library.held_out)"
    video = out / MEDIA / f"source_raw_corrected-{correct.name}.mp4"
    try:
        if _stale(video, correct / "stage.json"):
            clips = [MotionClip.load(retarget / "source" / f"{name}.npz"), MotionClip.load(retarget / "raw" / f"{name}.npz"),
                     MotionClip.load(correct / "corrected" / f"{name}.npz")]
            labels = [f"source (G1): {name}", "raw reference", "corrected reference"]
            clips = [c.slice(0, min(c.num_frames, int(VIDEO_SECONDS * c.fps) + 1)) for c in clips]
            render_clips(clips, video, progress=False, width=VIDEO_SIZE[0], height=VIDEO_SIZE[1], fps=VIDEO_FPS,
                         labels=labels)
    except (XMorphError, RuntimeError, OSError) as exc:  # e.g. no offscreen GL: say so in the report
        return None, f"not rendered: {exc}"
    return video.relative_to(out).as_posix(), name


def _media_lines(report: dict, out: Path) -> list[str]:
    """The report's "Learning curves" and "Videos" sections; records what was made in ``report["media"]``."""
    curves, missing = learning_curves(report, out)
    video, about = reference_video(report, out)
    tracked = report["stages"].get("evaluate_tracker", {}).get("figures", {}).get("video")
    tracked_path = Path(report["dirs"]["evaluate_tracker"]) / tracked if tracked else None
    tracked_rel = tracked_path.relative_to(out).as_posix() if tracked_path and tracked_path.is_file() else None
    report["media"] = {"curves": curves, "curves_missing": missing, "reference_video": video,
                       "reference_clip": about, "tracked_video": tracked_rel}
    keep = set(curves.values()) | {video}
    # media of earlier runs (other stage hashes) go; dot-files are writes in progress (another run sharing OUT)
    for old in (out / MEDIA).glob("[!.]*"):
        if old.relative_to(out).as_posix() not in keep:
            old.unlink()
    lines = []
    if curves or missing:
        lines += ["", "## Learning curves", ""]
        lines += [f"### {stage}\n\n![{stage}]({path})\n" for stage, path in curves.items()]
        lines += [f"- {stage}: no curves ({why})" for stage, why in missing.items()]
    lines += ["", "## Videos", ""]
    if video:
        lines += [f"G1 source | raw reference | corrected reference, held-out clip `{about}` (first "
                  f"{VIDEO_SECONDS:g} s): [{video}]({video})", "", f'<video src="{video}" controls loop width="720"></video>', ""]
    else:
        lines.append(f"- source | raw | corrected: {about}")
    if tracked_rel:
        lines += [f"Tracked by the student in MuJoCo (worst | best held-out clip, reference as a ghost): "
                  f"[{tracked_rel}]({tracked_rel})", "", f'<video src="{tracked_rel}" controls loop width="640"></video>']
    elif "evaluate_tracker" in report["stages"]:
        lines.append("- tracked: the evaluate_tracker stage wrote no video")
    return lines


def write_report(report: dict, out: Path, media: bool = True) -> None:
    """Write ``out/report.md`` and ``out/report.json``; ``media``: also the curves and videos (see the module doc)."""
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
    causal = report["stages"].get("evaluate_causal", {}).get("figures", {})
    if causal:
        lines += ["", "## Causal retargeter streamed on the held-out clips, against the corrected references", ""]
        lines += causal_tables(causal)
    tracking = report["stages"].get("evaluate_tracker", {}).get("figures", {})
    if tracking:
        randomised = tracking.get("tracking_randomised")  # absent with metrics.randomised: false
        lines += ["", "## Tracking quality of the student (paper Table 2 layout)", "",
                  "| metric | randomisation off |" + (" randomisation on |" if randomised else ""),
                  "|---|---|" + ("---|" if randomised else "")]
        for key, label in TABLE2:
            lines.append(f"| {label} | {_fmt(tracking['tracking'].get(key))} |"
                         + (f" {_fmt(randomised.get(key))} |" if randomised else ""))
    ablation = report["stages"].get("ablation", {}).get("figures", {})
    if ablation:
        lines += ["", f"## Reference ablation (paper Table 2 layout): teachers, seeds {ablation['seeds']}, on "
                  f"{ablation['refs']}", ""]
        lines += ablation_table(ablation)
    if media:
        lines += _media_lines(report, out)
    write_text_atomic(out / "report.md", "\n".join(lines) + "\n")
    write_text_atomic(out / "report.json", json.dumps(report, indent=2, default=float))
