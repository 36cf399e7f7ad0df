"""Domain randomisation per world (paper Tables 11–12), written into ``mujoco.batch`` per-simulation model
fields (``Batch.expand``) — no recompilation. Sampled at each world's reset; pushes and external wrenches
are applied between control steps.

Recipe keys (``track.randomisation``), each a range ``[lo, hi]`` (or a mapping of axis → range):
``friction`` (sliding friction of every geom), ``base_mass_offset`` (kg), ``base_mass_scale``, ``link_mass_scale``
(per non-base body), ``com_offset`` ({x,y,z}: m, base COM), ``kp_scale``, ``kd_scale`` (PD gains),
``push_interval_s``, ``push_lin_vel`` ({x,y}: m/s added to the base), ``push_ang_vel`` ({roll,pitch,yaw}: rad/s),
``external_force`` / ``external_torque`` ({x,y,z} or one range: N, N·m on the base, resampled every
``force_interval_s``), ``mount_offset`` ({x,y,z}: m) of ``mount_body`` (e.g. the Z1 arm's mount on B2).
"""

from __future__ import annotations

import numpy as np

AXES = {"x": 0, "y": 1, "z": 2, "roll": 0, "pitch": 1, "yaw": 2}


def _ranges(value, axes=("x", "y", "z")) -> dict[int, tuple[float, float]]:
    """{axis index: (lo, hi)} from a mapping of axis → range, or one range for every axis."""
    if isinstance(value, dict):
        bad = [k for k in value if k not in AXES]
        if bad:
            raise ValueError(f"unknown axis {bad[0]!r}; valid: {', '.join(axes)}")
        return {AXES[k]: (float(v[0]), float(v[1])) for k, v in value.items()}
    lo, hi = float(value[0]), float(value[1])
    return {AXES[a]: (lo, hi) for a in axes}


class Randomizer:
    def __init__(self, cfg: dict, env):
        self.cfg, self.env = dict(cfg), env
        b, m = env.batch, env.model
        self.rng = env.np_rng
        self.root = env.root_body_id
        self.fields = {}
        if "friction" in cfg:
            self.fields["geom_friction"] = m.geom_friction.copy()
        if any(k in cfg for k in ("base_mass_offset", "base_mass_scale", "link_mass_scale")):
            self.fields["body_mass"] = m.body_mass.copy()
        if "com_offset" in cfg:
            self.fields["body_ipos"] = m.body_ipos.copy()
        self.servos = "kp_scale" in cfg or "kd_scale" in cfg       # written through env.set_servo_kp / servo_params
        if self.servos:
            self.kp0 = m.actuator_gainprm[env.act_index, 0].copy()
            self.kd0 = -m.actuator_biasprm[env.act_index, 2].copy()
        if "mount_offset" in cfg:
            name = cfg.get("mount_body")
            if not name:
                raise ValueError("randomisation.mount_offset needs mount_body (the arm's root body, e.g. z1/link00)")
            self.mount = m.body(name).id
            self.fields["body_pos"] = m.body_pos.copy()
        self.arrays = {f: b.expand(f) for f in self.fields}
        self.setconst = any(f in self.fields for f in ("body_mass", "body_ipos", "body_pos"))
        n = env.N
        self.next_push = np.full(n, np.inf)
        self.next_force = np.full(n, np.inf)
        self.wrench = np.zeros((n, 6))
        self.step_count = 0

    def _u(self, lo, hi, size):
        return self.rng.uniform(lo, hi, size)

    def _interval(self, key, default):
        lo, hi = self.cfg.get(key, default)
        return self._u(lo, hi, None) / self.env.control_dt

    def on_reset(self, ids: np.ndarray) -> None:
        c, a, n = self.cfg, self.arrays, len(ids)
        if "geom_friction" in a:
            f = self._u(*c["friction"], (n, 1))
            a["geom_friction"][ids, :, 0] = f
        if "body_mass" in a:
            mass = np.repeat(self.fields["body_mass"][None], n, 0)
            if "link_mass_scale" in c:
                mass[:, 1:] *= self._u(*c["link_mass_scale"], (n, mass.shape[1] - 1))
            if "base_mass_scale" in c:
                mass[:, self.root] = self.fields["body_mass"][self.root] * self._u(*c["base_mass_scale"], n)
            if "base_mass_offset" in c:
                mass[:, self.root] += self._u(*c["base_mass_offset"], n)
            a["body_mass"][ids] = np.maximum(mass, 1e-3)
        if "body_ipos" in a:
            ipos = np.repeat(self.fields["body_ipos"][None], n, 0)
            for ax, (lo, hi) in _ranges(c["com_offset"]).items():
                ipos[:, self.root, ax] += self._u(lo, hi, n)
            a["body_ipos"][ids] = ipos
        if self.servos:
            act = self.env.act_index
            kp_s = self._u(*c.get("kp_scale", (1, 1)), (n, len(act)))
            kd_s = self._u(*c.get("kd_scale", (1, 1)), (n, len(act)))
            _, bias = self.env.servo_params()
            bias[np.asarray(ids)[:, None], act, 2] = -self.kd0 * kd_s
            self.env.set_servo_kp(ids, self.kp0 * kp_s)
        if "body_pos" in a:
            pos = np.repeat(self.fields["body_pos"][None], n, 0)
            for ax, (lo, hi) in _ranges(c["mount_offset"]).items():
                pos[:, self.mount, ax] += self._u(lo, hi, n)
            a["body_pos"][ids] = pos
        if self.setconst:
            self.env.batch.set_const(ids)
        if "push_lin_vel" in c or "push_ang_vel" in c:
            self.next_push[ids] = self.step_count + np.array([self._interval("push_interval_s", (10, 15)) for _ in ids])
        if "external_force" in c or "external_torque" in c:
            self.next_force[ids] = self.step_count
        self.env._xfrc[ids] = 0.0

    def before_step(self) -> None:
        env, c = self.env, self.cfg
        self.step_count += 1
        due = np.flatnonzero(self.next_push <= self.step_count)
        if len(due):
            qv = env._qvel
            if "push_lin_vel" in c:
                for ax, (lo, hi) in _ranges(c["push_lin_vel"], ("x", "y")).items():
                    qv[due, env.root_dof[ax]] += self._u(lo, hi, len(due))
            if "push_ang_vel" in c:
                for ax, (lo, hi) in _ranges(c["push_ang_vel"], ("roll", "pitch", "yaw")).items():
                    qv[due, env.root_dof[3 + ax]] += self._u(lo, hi, len(due))
            self.next_push[due] = self.step_count + np.array([self._interval("push_interval_s", (10, 15)) for _ in due])
        due = np.flatnonzero(self.next_force <= self.step_count)
        if len(due):
            w = np.zeros((len(due), 6))
            for key, off in (("external_force", 0), ("external_torque", 3)):
                if key in c:
                    for ax, (lo, hi) in _ranges(c[key]).items():
                        w[:, off + ax] = self._u(lo, hi, len(due))
            env._xfrc[due, self.root] = w
            self.next_force[due] = self.step_count + np.array([self._interval("force_interval_s", (1, 3)) for _ in due])
