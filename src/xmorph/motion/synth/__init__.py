"""Procedural motion library: kinematically clean gaits and behaviours for any robot spec.

``synthesize(spec, "trot", seconds=8, params={"speed": 0.8}, seed=0)`` → a :class:`Synthesis` whose
``clip`` is a labelled MotionClip. Gaits and behaviours are registries (``GAITS``, ``BEHAVIOURS``);
everything robot-specific is derived from the spec (:mod:`xmorph.motion.synth.morphology`).
See ``docs/motion-library.md``.
"""

from __future__ import annotations

import numpy as np

from xmorph.errors import XMorphError
from xmorph.motion.synth.behaviours import BEHAVIOURS, behaviour, get_behaviour, resolve_params
from xmorph.motion.synth.core import Synthesis, run_schedule
from xmorph.motion.synth.gaits import GAITS, valid_gaits
from xmorph.motion.synth.morphology import analyse
from xmorph.motion.synth.plan import LimbTask, Segment

GENERATOR_VERSION = "1"

__all__ = ["BEHAVIOURS", "GAITS", "GENERATOR_VERSION", "LimbTask", "Segment", "Synthesis", "analyse", "available_behaviours",
           "behaviour", "run_schedule", "synthesize", "valid_gaits"]


def available_behaviours(spec) -> dict[str, str | None]:
    """Behaviour name → None if ``spec`` can perform it, else the reason it cannot."""
    morph = analyse(spec)
    return {name: b.available(morph) for name, b in sorted(BEHAVIOURS.items())}


def synthesize(spec, name: str, seconds: float | None = None, params: dict | None = None, seed: int = 0,
               fps: float = 30.0, clip_name: str = "") -> Synthesis:
    """One clip of behaviour ``name`` on ``spec`` (deterministic by ``seed``); label and commands in ``clip.meta``."""
    b = get_behaviour(name)
    morph = analyse(spec)
    reason = b.available(morph)
    if reason:
        can = [n for n, r in available_behaviours(spec).items() if r is None]
        raise XMorphError(f"robot {spec.name!r} cannot do {name!r}: {reason} — behaviours it can do: {', '.join(can)}")
    p = resolve_params(b, dict(params or {}))
    if seconds is not None:
        p["seconds"] = float(seconds)
    if p["seconds"] is not None and not 1.5 <= float(p["seconds"]) <= 600:
        raise XMorphError(f"seconds={p['seconds']} is out of range — give 1.5 … 600 s")
    rng = np.random.default_rng(seed)
    segments, label = b.build(morph, p, rng)
    commands = [{k: round(float(v), 6) if isinstance(v, float) else v for k, v in vars(s).items()
                 if k != "limbs" and v not in (None, 0.0, {})} | {"limbs": [vars(t) for t in s.limbs]}
                for s in segments]
    meta = {"behaviour": name, "params": {k: v for k, v in p.items() if v is not None}, "seed": int(seed),
            "commands": commands, "generator_version": GENERATOR_VERSION}
    out = run_schedule(spec, segments, fps=fps, name=clip_name or name, label=label, meta=meta)
    if out.clamps:
        out.clip.meta["label"] = label + " (clamped)"
    return out
