"""Static figures (matplotlib, Agg backend): a clip's joint trajectories by part, root velocity in the heading
frame and yaw rate, and foot heights with the contact rule of :mod:`xmorph.viz.contact` (:func:`plot_clip`);
learning curves of a training run's metric rows (:func:`plot_curves`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from xmorph.motion.clip import MotionClip
from xmorph.motion.features import clip_to_features
from xmorph.motion.synth.plan import true_runs
from xmorph.viz.contact import foot_contacts

ROW_HEIGHT = 2.1  # inches per subplot
WIDTH = 11.0  # inches
DPI = 100
GAIT_ROW = 0.6  # relative height of the contact (gait) diagram


def plot_clip(clip: MotionClip, out: str | Path, spec=None, dpi: int = DPI) -> Path:
    """Write a PNG of ``clip``: one subplot per part (joint angles, rad; legend with the joint names), then root
    velocity in the local heading frame (m/s) and yaw rate (rad/s) for floating-base robots, then foot heights
    (contact surface above the floor, m) with the contact height dashed, and a contact (gait) diagram
    (:mod:`xmorph.viz.contact`). Returns ``out``."""

    from matplotlib.figure import Figure

    from xmorph.spec import load_robot

    spec = spec or load_robot(clip.robot)
    clip.check_robot(spec)
    t = np.arange(clip.num_frames) / clip.fps
    q = clip.joint_pos.double().numpy()
    groups = [(part, joints) for part, joints in spec.parts.items() if joints]
    in_parts = {j for _, joints in groups for j in joints}
    other = [j for j in spec.joint_names if j not in in_parts]
    if other:
        groups.append(("other", other))
    floating = not spec.fixed_base
    contacts = foot_contacts(clip, spec) if spec.feet else None
    ratios = [1.0] * (len(groups) + (2 if floating else 0)) + ([1.0, GAIT_ROW] if contacts is not None else [])
    fig = Figure(figsize=(WIDTH, ROW_HEIGHT * sum(ratios)), dpi=dpi, layout="constrained")
    axes = fig.subplots(len(ratios), 1, sharex=True, squeeze=False, gridspec_kw={"height_ratios": ratios})[:, 0]
    title = f"{clip.name or 'clip'} — {clip.robot}, {clip.num_frames} frames at {clip.fps:g} fps ({clip.duration:.2f} s)"
    fig.suptitle(title)
    row = 0
    for part, joints in groups:
        ax = axes[row]
        for j in joints:
            ax.plot(t, q[:, spec.joint_names.index(j)], lw=1.2, label=j)
        ax.set_ylabel(f"{part}\n(rad)")
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7, frameon=False,
                  ncol=1 if len(joints) <= 8 else 2)
        row += 1
    if floating:
        features = clip_to_features(clip).double().numpy()
        n = len(clip.joint_names)
        ax = axes[row]
        for k, name in enumerate(("v_x (forward)", "v_y (left)", "v_z (up)")):
            ax.plot(t, features[:, n + k], lw=1.2, label=name)
        ax.set_ylabel("root velocity\nheading frame (m/s)")
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7, frameon=False)
        ax = axes[row + 1]
        ax.plot(t, features[:, n + 3], lw=1.2, color="tab:purple", label="ω_z")
        ax.set_ylabel("yaw rate\n(rad/s)")
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7, frameon=False)
        row += 2
    if contacts is not None:
        ax = axes[row]
        gait = axes[row + 1]
        half = 0.5 / clip.fps
        for k, name in enumerate(contacts.names):
            line, = ax.plot(t, contacts.height[:, k], lw=1.2, label=name)
            spans = true_runs(contacts.contact[:, k])
            gait.broken_barh([(t[a] - half, t[b - 1] - t[a] + 2 * half) for a, b in spans], (k - 0.4, 0.8),
                             color=line.get_color())
        ax.axhline(contacts.contact_height, color="k", lw=0.7, ls="--")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel("foot sole height\nabove floor (m)")
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7, frameon=False,
                  title=f"dashed: contact height\n{contacts.contact_height:g} m", title_fontsize=7)
        gait.set_yticks(range(len(contacts.names)), contacts.names, fontsize=7)
        gait.set_ylim(len(contacts.names) - 0.5, -0.5)
        gait.set_ylabel(f"contact\n(≤ {contacts.contact_speed:g} m/s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    return _save(fig, out)


def plot_curves(rows: list[dict], x: str, keys: list[str], out: str | Path, title: str = "", dpi: int = DPI) -> Path:
    """Write a PNG of learning curves: one small subplot per key of ``keys``, its values against ``x`` over the
    ``rows`` (dicts, e.g. the lines of a ``metrics.jsonl``) that hold a finite number for both. Keys no row
    holds are left out; raises ``ValueError`` when none is left. Returns ``out``."""
    from matplotlib.figure import Figure

    series = []
    for key in keys:
        pts = [(r[x], r[key]) for r in rows if _finite(r.get(x)) and _finite(r.get(key))]
        if pts:
            series.append((key, np.asarray(pts, dtype=np.float64)))
    if not series:
        raise ValueError(f"no row holds {x!r} and any of {keys}")
    cols = min(len(series), 3)
    nrows = -(-len(series) // cols)
    height = 2.4 * nrows + 0.4
    fig = Figure(figsize=(WIDTH, height), dpi=dpi)   # fixed margins (inches): a constrained layout costs ~1 s a figure
    axes = fig.subplots(nrows, cols, squeeze=False, gridspec_kw=dict(left=0.06, right=0.98, bottom=0.5 / height,
                                                                      top=1 - 0.75 / height, wspace=0.25, hspace=0.55)
                        ).ravel()
    for ax, (key, pts) in zip(axes, series):
        ax.plot(pts[:, 0], pts[:, 1], lw=1.2, marker="." if len(pts) < 30 else None)
        ax.set_title(key, fontsize=9)
        ax.set_xlabel(x, fontsize=8)
        ax.grid(alpha=0.3)
    for ax in axes[len(series):]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    return _save(fig, out)


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)


def _save(fig, out: str | Path) -> Path:
    """Save ``fig`` as PNG to ``out`` atomically (a temporary file, then a rename)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp.png")
    try:
        fig.savefig(tmp, format="png")
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out
