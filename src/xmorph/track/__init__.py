"""Tracking: the batched TorchRL/MuJoCo env, its terms, domain randomisation and the PPO teacher.

Modules: ``config`` (recipe ``track:`` → dataclasses), ``reference`` (library, adaptive sampling, synthetic
test clips), ``terms`` (observation/reward/termination registries), ``env`` (TrackingEnv), ``randomize``,
``ppo`` (teacher training), ``bench`` (``xmorph bench-env``). Heavy imports stay inside the modules.
"""
