"""Gait patterns: per-contact phase offsets from the contacts' layout (side, row), duty factor, cycle period.

A contact is in stance while ``(Φ(t) + offset) mod 1 < duty``, Φ the gait clock (cycles). Offsets come from
the layout only, so every pattern works on any robot with enough rows of legs:

    walk    biped: left/right alternate; ≥ 2 rows: lateral-sequence walk (back-to-front on each side)
    trot    diagonal pairs (any legs whose side + row has the same parity): quadruped trot, hexapod tripod
    pace    same-side legs together
    bound   front/back rows alternate
    tripod  as trot, for ≥ 3 rows (L1-R2-L3 vs R1-L2-R3)
    ripple  back-to-front wave on each side, sides half a cycle apart
    wave    one leg at a time, back to front, left side then right
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from xmorph.errors import XMorphError, closest


@dataclass(frozen=True)
class Gait:
    name: str
    offset: Callable[[int, int, int], float]   # (side, row, rows) → phase offset in [0, 1)
    duty: Callable[[int], float]                # rows → duty factor
    period: float                               # × the robot's natural period
    min_rows: int = 1
    min_contacts: int = 2
    description: str = ""


def _walk_offset(side: int, row: int, rows: int) -> float:
    if rows == 1:
        return 0.5 * side
    return (0.5 * side + (rows - 1 - row) * 0.5 / rows) % 1.0


GAITS: dict[str, Gait] = {
    "walk": Gait("walk", _walk_offset, lambda rows: 0.6 if rows == 1 else 0.75, 1.5,
                 description="biped walk (left/right alternate) or lateral-sequence walk"),
    "trot": Gait("trot", lambda s, r, n: 0.5 * ((s + r) % 2), lambda rows: 0.5, 1.0, min_rows=2,
                 description="diagonal pairs"),
    "pace": Gait("pace", lambda s, r, n: 0.5 * s, lambda rows: 0.5, 1.0, min_rows=2,
                 description="same-side legs together"),
    "bound": Gait("bound", lambda s, r, n: 0.5 * (r % 2), lambda rows: 0.5, 0.9, min_rows=2,
                  description="front and back rows alternate"),
    "tripod": Gait("tripod", lambda s, r, n: 0.5 * ((s + r) % 2), lambda rows: 0.5, 1.0, min_rows=3,
                   description="alternating tripods L1-R2-L3 / R1-L2-R3"),
    "ripple": Gait("ripple", lambda s, r, n: (0.5 * s + (n - 1 - r) / n) % 1.0, lambda rows: 0.65, 1.3, min_rows=3,
                   description="back-to-front wave per side, sides half a cycle apart"),
    "wave": Gait("wave", lambda s, r, n: (s * n + (n - 1 - r)) / (2 * n), lambda rows: 1 - 0.8 / (2 * rows), 1.8,
                 min_rows=2, description="one leg at a time, back to front"),
}


def get_gait(name: str, morph=None) -> Gait:
    """The gait ``name``; with ``morph``, check that the robot has the legs it needs."""
    if name not in GAITS:
        raise XMorphError(f"unknown gait {name!r} — {closest(name, list(GAITS))}")
    gait = GAITS[name]
    if morph is not None:
        valid = valid_gaits(morph)
        if name not in valid:
            raise XMorphError(f"gait {name!r} needs {gait.min_rows} rows of legs; robot {morph.spec.name!r} has "
                              f"{len(morph.contacts)} contacts in {morph.rows} row(s) — valid gaits for it: "
                              f"{', '.join(valid) or 'none'}")
    return gait


def valid_gaits(morph) -> list[str]:
    n = len(morph.contacts)
    return [g.name for g in GAITS.values() if morph.rows >= g.min_rows and n >= g.min_contacts]
