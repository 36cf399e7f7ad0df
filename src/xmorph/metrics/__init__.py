"""Motion quality metrics: reference quality (paper Table 1) and tracking quality (Table 2); see docs/metrics.md.

The parameter dataclasses load eagerly (light); the metric functions load on first use (torch, MuJoCo).
"""

from importlib import import_module

from xmorph.metrics.params import FootParams, MetricsError, ReferenceMetricParams, TrackingMetricParams

_LAZY = {
    "REFERENCE_UNITS": "reference", "ReferenceSamples": "reference", "reference_metrics": "reference",
    "reference_metrics_batch": "reference", "reference_samples": "reference", "summarise_reference": "reference",
    "TRACKING_UNITS": "tracking", "tracking_metrics": "tracking", "joint_errors": "tracking", "foot_contact_offsets": "common",
}

__all__ = ["FootParams", "MetricsError", "ReferenceMetricParams", "TrackingMetricParams", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(f"xmorph.metrics.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'xmorph.metrics' has no attribute {name!r}")
