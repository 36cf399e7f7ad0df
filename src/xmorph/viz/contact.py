"""Foot contact along a clip, for drawing: the contact rule of the reference metrics (:mod:`xmorph.metrics`),
kinematic (no physics). With h[t, k] the height of foot k's contact surface above the ground (the foot point
minus its collision-sphere radius, see :func:`xmorph.metrics.common.foot_contact_offsets`) and u[t, k] its
horizontal speed (central differences),

    contact[t, k] = h[t, k] ≤ contact_height   and   u[t, k] ≤ contact_speed

with the thresholds of :class:`xmorph.metrics.ReferenceMetricParams` (by default 5 cm and 0.10 m/s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from xmorph.motion.clip import MotionClip


@dataclass
class FootContacts:
    """Per-frame foot contact of a clip.

    Attributes:
        names: the foot points (``spec.feet``), K of them.
        contact: [T, K] bool.
        height: [T, K] height of each foot's contact surface above the ground (m; < 0: inside it).
        speed: [T, K] horizontal speed (m/s).
        offset: [K] height of each foot point above its contact surface (m): the foot-sphere radius, or 0.
        contact_height: the height (m) at or below which a slow foot is in contact.
        contact_speed: the horizontal speed (m/s) at or below which a low foot is in contact.
    """

    names: list[str]
    contact: np.ndarray
    height: np.ndarray
    speed: np.ndarray
    offset: np.ndarray
    contact_height: float
    contact_speed: float


def foot_contacts(clip: MotionClip, spec, params=None) -> FootContacts:
    """Contact flags of ``spec.feet`` along ``clip``; ``params`` a ReferenceMetricParams (default thresholds)."""
    from xmorph.metrics import ReferenceMetricParams
    from xmorph.metrics.common import foot_track, resolve_foot_offsets

    params = params or ReferenceMetricParams()
    clip.check_robot(spec)
    if not spec.feet:
        empty = np.zeros((clip.num_frames, 0))
        return FootContacts([], empty.astype(bool), empty, empty, np.zeros(0), params.contact_height,
                            params.contact_speed)
    feet = foot_track(clip, spec, params)
    height, speed = feet.height.double().numpy(), feet.speed.double().numpy()
    contact = (height <= params.contact_height) & (speed <= params.contact_speed)
    return FootContacts(list(spec.feet), contact, height, speed, resolve_foot_offsets(spec, params),
                        params.contact_height, params.contact_speed)
