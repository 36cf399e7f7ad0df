"""Figure of the reference-quality ablation: raw vs corrected per Table-1 metric, with the paper's values."""

from __future__ import annotations

from pathlib import Path


def ablation_figure(result: dict, path: str | Path) -> Path:
    """Bar chart (PNG) of raw / corrected / paper-corrected values per metric, normalised by the raw value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from xmorph.commands.correct import PAPER_TABLE1, TABLE1_NAMES

    keys = list(TABLE1_NAMES)
    m = result["metrics"]
    fig, ax = plt.subplots(figsize=(9, 3.4))
    xs = range(len(keys))
    ratio = [m[k]["corrected"] / m[k]["raw"] if m[k]["raw"] else 0.0 for k in keys]
    paper = [PAPER_TABLE1[k][1] / PAPER_TABLE1[k][0] for k in keys]
    ax.bar([x - 0.2 for x in xs], [1.0] * len(keys), 0.2, label="raw", color="#bbbbbb")
    ax.bar(list(xs), ratio, 0.2, label="corrected (xmorph)", color="#3b7dd8")
    ax.bar([x + 0.2 for x in xs], paper, 0.2, label="corrected (paper)", color="#e69f00")
    ax.set_xticks(list(xs), [TABLE1_NAMES[k] for k in keys], rotation=15, fontsize=8)
    ax.set_ylabel("value / raw value")
    ax.set_title(f"{result.get('task', '')}: {result['clips']} clips")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
