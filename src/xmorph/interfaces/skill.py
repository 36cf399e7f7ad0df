"""Text to skill: text → a G1 motion (retrieved or generated) → retarget → correct → the robot's reference.

A :class:`MotionSource` turns text into a G1 :class:`MotionClip`. The built-in one,
:class:`LabelRetriever`, ranks labelled clips (the synthesized libraries' labels and any user clip
whose ``meta['label']`` is set) by TF-IDF cosine similarity — local, no network. A text-to-motion
generator (e.g. Kimodo) plugs in by implementing the same one-method protocol.
"""

from __future__ import annotations

import json
import math
import re
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip

STOP_WORDS = {"a", "an", "the", "and", "then", "to", "of", "at", "with", "while", "in", "on", "for", "it", "its"}


class MotionSource(Protocol):
    """Anything that makes a G1 motion from text."""

    def generate(self, text: str) -> tuple[MotionClip, dict]:
        """The clip and a record of how it was chosen or made (e.g. ``{"score": 0.8, "label": ...}``)."""
        ...


def tokens(text: str) -> list[str]:
    """Lower-case word tokens without stop words; numbers kept (speeds, counts)."""
    return [t for t in re.findall(r"[a-z]+|\d+(?:\.\d+)?", text.lower()) if t not in STOP_WORDS]


@dataclass
class Match:
    score: float
    label: str
    path: Path


class LabelRetriever:
    """TF-IDF retrieval over clip labels. ``paths``: clip files (xmorph .npz) with their labels."""

    def __init__(self, labelled: list[tuple[Path, str]]):
        if not labelled:
            raise XMorphError("no labelled clips to retrieve from — build a library (`xmorph library build`) "
                              "or label your clips (meta['label'])")
        self.items = labelled
        docs = [Counter(tokens(label)) for _, label in labelled]
        df = Counter(t for d in docs for t in d)
        self.idf = {t: math.log((1 + len(docs)) / (1 + n)) + 1 for t, n in df.items()}
        self.vectors = [self._vector(d) for d in docs]

    @classmethod
    def from_dirs(cls, dirs: list[Path]) -> "LabelRetriever":
        """Labelled clips from library folders (``index.json``) and plain folders of labelled clips."""
        labelled = []
        for d in map(Path, dirs):
            index = d / "index.json"
            if index.is_file():
                labelled += [(d / c["file"], c["label"]) for c in json.loads(index.read_text())["clips"]]
                continue
            for path in sorted(d.glob("*.npz")):
                label = MotionClip.load(path).meta.get("label")
                if label:
                    labelled.append((path, label))
        return cls(labelled)

    def _vector(self, counts: Counter) -> dict[str, float]:
        v = {t: n * self.idf.get(t, 0.0) for t, n in counts.items()}
        norm = math.sqrt(sum(x * x for x in v.values())) or 1.0
        return {t: x / norm for t, x in v.items()}

    def search(self, text: str, k: int = 5) -> list[Match]:
        """The ``k`` best clips for ``text``, best first (cosine similarity in [0, 1])."""
        q = self._vector(Counter(tokens(text)))
        scores = [sum(w * v.get(t, 0.0) for t, w in q.items()) for v in self.vectors]
        order = sorted(range(len(scores)), key=lambda i: -scores[i])[:k]
        return [Match(scores[i], self.items[i][1], self.items[i][0]) for i in order]

    def generate(self, text: str) -> tuple[MotionClip, dict]:
        best = self.search(text, k=3)
        if best[0].score <= 0:
            raise XMorphError(f"no clip label shares a word with {text!r} — try words such as "
                              f"{', '.join(sorted({m.label.split()[0] for m in self.search('walk', 5)}))}")
        return MotionClip.load(best[0].path), {"chosen": best[0].label, "score": round(best[0].score, 4),
                                                "file": str(best[0].path),
                                                "runners_up": [(m.label, round(m.score, 4)) for m in best[1:]]}


def text_to_reference(text: str, run: str | Path, source: MotionSource | None = None) -> dict:
    """Text → G1 clip → raw and corrected robot references, with the checkpoints of pipeline run ``run`` (the
    corrected one re-stepped when the run's ``correct`` stage re-stepped its references: recipe ``restep:``).

    Returns ``{"source": clip, "raw": clip, "corrected": clip, "choice": {...}}``, plus ``"tracked"`` (the
    robot's executed motion in MuJoCo) and ``"tracking"`` (its Table 2 metrics, falls) when the run has a
    trained student tracker.
    """
    from xmorph.correct.train import correct_clip
    from xmorph.pipeline.stages import recorded_restep
    from xmorph.retarget.infer import retarget_clip
    from xmorph.spec.task import load_task

    report = json.loads((Path(run) / "report.json").read_text())
    dirs = {k: Path(v) for k, v in report["dirs"].items()}
    source = source or LabelRetriever.from_dirs([dirs["library"] / "source"])
    g1, choice = source.generate(text)
    task = load_task(report["task"])
    raw = retarget_clip(dirs["retarget_train"] / "best.pt", g1)
    corrected = correct_clip(dirs["correct_train"], raw, task.target,  # the run dir: best.pt, else last.pt
                             recorded_restep(dirs["correct"]))      # re-stepped as the run's references are
    for clip in (raw, corrected):
        clip.meta["label"] = choice.get("chosen", text)
    result = {"source": g1, "raw": raw, "corrected": corrected, "choice": choice}
    student = dirs.get("track_student")
    if student is not None and (student / "checkpoint.pt").is_file():
        from xmorph.track.evaluate import load_policy, rollout, score

        corrected.name = corrected.name or "skill"
        runs = rollout(load_policy(student), [corrected])
        result["tracked"] = runs[0].executed
        result["tracking"] = score(runs, task.target)["pooled"]
    return result
