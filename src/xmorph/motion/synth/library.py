"""Labelled motion libraries: a balanced mix of gaits, speeds, turns and behaviours, as clips + ``index.json``.

``build_library(spec, minutes, out)`` writes ``clips/NNNN_<behaviour>.npz`` and ``index.json`` (atomically,
after every clip), and skips clips already written, so a killed build resumes where it stopped.
``default_library(robot)`` builds one into the cache (``$XMORPH_CACHE``, default ``~/.cache/xmorph``) on first use.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Callable

import numpy as np

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.synth.behaviours import BEHAVIOURS, max_speed
from xmorph.motion.synth.morphology import analyse

INDEX = "index.json"
DEFAULT_MINUTES = 10.0
MIX = {"gait": 0.45, "transition": 0.2, "stand": 0.15, "limb": 0.2}   # share of the library's time


def _choices(morph, rng) -> Callable[[str], tuple[str, dict]]:
    """A sampler: category → (behaviour, params) with randomised commands."""
    avail = {n: b for n, b in BEHAVIOURS.items() if b.available(morph) is None}
    by_tag: dict[str, list[str]] = {}
    for n, b in avail.items():
        for tag in b.tags:
            by_tag.setdefault(tag, []).append(n)

    def sample(category: str) -> tuple[str, dict]:
        names = sorted(by_tag.get(category, []))
        if not names:
            return "stand", {}
        name = names[int(rng.integers(len(names)))]
        p: dict = {"seconds": float(rng.uniform(6.0, 12.0))}
        if category == "gait" and name in avail and "speed" in BEHAVIOURS[name].params and name != "walk_reach":
            vmax = max_speed(morph, name, 0)
            p["speed"] = float(rng.uniform(0.15, 1.0) * vmax * (1 if rng.random() < 0.85 else -0.5))
            u = rng.random()
            wmax = min(1.2, max_speed(morph, name, 2))
            if u < 0.3:
                p["turn"] = float(rng.uniform(0.3, 0.8) * wmax * rng.choice([-1, 1]))
            elif u < 0.5:
                p["yaw_rate"] = float(rng.uniform(0.1, 0.4) * wmax * rng.choice([-1, 1]))
            elif u < 0.6:
                p["lateral"] = float(rng.uniform(0.1, 0.4) * max_speed(morph, name, 1) * rng.choice([-1, 1]))
            if rng.random() < 0.2:
                p["height"] = float(rng.uniform(0.3, 0.7) * morph.reach["height_min"])
        if name == "turn_in_place":
            p["yaw_rate"] = float(rng.uniform(0.3, 1.0) * min(1.2, max_speed(morph, "trot" if morph.rows == 2 else
                                                                                 ("walk" if morph.rows == 1 else "tripod"), 2))
                                  * rng.choice([-1, 1]))
        return name, p

    return sample


def plan_library(spec, minutes: float, seed: int = 0) -> list[dict]:
    """The clip list (behaviour, params, seed) of a library: categories balanced by time."""
    if not 0 < minutes <= 600:
        raise XMorphError(f"--minutes {minutes} is out of range — give 0 < minutes ≤ 600")
    morph = analyse(spec)
    rng = np.random.default_rng(seed)
    sample = _choices(morph, rng)
    target = minutes * 60.0
    spent = {k: 0.0 for k in MIX}
    entries, total = [], 0.0
    while total < target:
        cat = min(MIX, key=lambda k: spent[k] / MIX[k])
        name, p = sample(cat)
        p["seconds"] = min(p["seconds"], max(2.0, target - total + 0.5))
        entries.append({"id": len(entries), "behaviour": name, "params": p, "seed": int(rng.integers(2**31)),
                        "category": cat})
        spent[cat] += p["seconds"]
        total += p["seconds"]
    return entries


def _write_json_atomic(path: Path, payload) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(payload, indent=1))
    os.replace(tmp, path)


def build_library(spec, minutes: float, out: str | Path, seed: int = 0, fps: float = 30.0,
                  progress: Callable[[int, int, str], None] | None = None) -> dict:
    """Synthesize a library into ``out`` (resumable); returns the index."""
    from xmorph.motion.synth import GENERATOR_VERSION, synthesize

    out = Path(out)
    (out / "clips").mkdir(parents=True, exist_ok=True)
    entries = plan_library(spec, minutes, seed)
    index_path = out / INDEX
    old = {}
    if index_path.exists():
        try:
            old = {c["file"]: c for c in json.loads(index_path.read_text()).get("clips", [])}
        except (ValueError, KeyError):
            old = {}
    clips = []
    header = {"robot": spec.name, "minutes": minutes, "seed": seed, "fps": fps, "generator_version": GENERATOR_VERSION,
              "spec_hash": spec_hash(spec)}
    for k, e in enumerate(entries):
        rel = f"clips/{e['id']:04d}_{e['behaviour']}.npz"
        path = out / rel
        if path.exists() and rel in old:
            clips.append(old[rel])
        else:
            res = synthesize(spec, e["behaviour"], params=e["params"], seed=e["seed"], fps=fps,
                             clip_name=f"{spec.name}_{e['id']:04d}_{e['behaviour']}")
            res.clip.meta["category"] = e["category"]
            res.clip.save(path)
            clips.append({"file": rel, "behaviour": e["behaviour"], "label": res.clip.meta["label"],
                          "category": e["category"], "params": e["params"], "seed": e["seed"],
                          "frames": res.clip.num_frames, "seconds": round(res.clip.duration, 4),
                          "clamps": res.clamps})
            _write_json_atomic(index_path, {**header, "complete": False, "clips": clips})
        if progress:
            progress(k + 1, len(entries), clips[-1]["label"])
    index = {**header, "complete": True, "clips": clips}
    _write_json_atomic(index_path, index)
    return index


def load_library(path: str | Path) -> list[MotionClip]:
    path = Path(path)
    index = json.loads((path / INDEX).read_text())
    return [MotionClip.load(path / c["file"]) for c in index["clips"]]


def spec_hash(spec) -> str:
    """Hash of the robot's spec + MJCF text and the generator version (the cache key)."""
    from xmorph.motion.synth import GENERATOR_VERSION

    h = hashlib.sha256()
    h.update(Path(spec.file).read_bytes())
    h.update(spec.mjcf().to_xml_string().encode())
    h.update(GENERATOR_VERSION.encode())
    for f in sorted(Path(__file__).parent.glob("*.py")):
        h.update(f.read_bytes())
    return h.hexdigest()[:12]


def cache_root() -> Path:
    return Path(os.environ.get("XMORPH_CACHE", Path.home() / ".cache" / "xmorph")) / "library"


def default_library(robot: str, minutes: float = DEFAULT_MINUTES, progress=None) -> Path:
    """The default library of ``robot`` (g1, go2, yuna, b2_z1, or any spec), built into the cache on first use."""
    from xmorph.spec import load_robot

    spec = load_robot(robot)
    path = cache_root() / f"{spec.name}-{spec_hash(spec)}"
    index = path / INDEX
    if index.exists():
        try:
            if json.loads(index.read_text()).get("complete"):
                return path
        except ValueError:
            pass
    build_library(spec, minutes, path, seed=0, progress=progress)
    return path
