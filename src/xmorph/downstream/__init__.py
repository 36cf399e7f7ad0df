"""Downstream task learning from a transferred motion prior (paper §4.1), with the from-scratch baseline.

``config`` (the recipe's ``downstream:`` section), ``scene`` (task objects composed with dm_control.mjcf),
``terms`` (task observation/reward/termination terms in the tracking registries), ``env`` (TaskEnv, a
TrackingEnv with the object), ``train`` (prior variants none | action | shaping | warmstart on the PPO
teacher loop), ``report`` (success rate / return vs env steps over seeds). See ``docs/downstream.md``.
"""

PRIORS = ("none", "action", "shaping", "warmstart")   # the prior variants (``--prior``)
