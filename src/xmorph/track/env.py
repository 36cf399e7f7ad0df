"""Batched tracking environment: a TorchRL ``EnvBase`` with batch size [N] over N MuJoCo worlds of one robot.

Stepping runs in C: one ``mujoco.batch.Batch(model, N, nthread)`` holds the N worlds' state rows and advances
all of them ``decimation`` physics steps per control step on its thread pool (``step(nstep=decimation,
stage=mjSTAGE_POS)``, so kinematic outputs are current). Torch does the rest on [N, ...] tensors: reading the
bound state (qpos, qvel, xpos, site_xpos, actuator_force, contact sensors), the reference look-ups, the
observation/reward/termination terms and the APEX action prior. No Python loop over worlds.

Action: joint targets for the model's PD servos (the spec's gains, or ``env.kp/kd`` of the recipe),
``q* = q0 + s·a + λ (q̂_{t+1} − q)`` — the policy's joint-position command plus the APEX decaying prior toward
the next reference frame (``env.action_offset: reference`` puts q̂_{t+1} in place of the default pose q0);
λ = ``env.prior_scale`` follows the recipe schedule (``track.prior``). The prior is evaluated by the servos at
every physics substep with the current q (as APEX / DecAP compute their prior torque), not held from the control
step: τ = Kp(q* − q) − Kd q̇ = Kp(1+λ)(c − q) − Kd q̇ with the command c = (q0 + s·a + λ q̂)/(1+λ) and the servo
stiffness Kp(1+λ) written per world (``Batch.expand``). A prior held over the 4 substeps is a delayed feedback
loop that oscillates at stiff gains (Yuna, Kp 300).
Contacts: MuJoCo contact sensors (``found``, net force) on each foot's body and on the undesired-contact bodies.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass

import mujoco
import numpy as np
import torch
from mujoco.batch import Batch, SimulationError
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from xmorph.metrics.common import foot_contact_offsets
from xmorph.track import quat
from xmorph.track import terms as T
from xmorph.track.config import TrackConfig
from xmorph.track.reference import AdaptiveSampler, ReferenceLibrary, load_references

GRAVITY = torch.tensor([0.0, 0.0, -1.0])


class _TrackingSpec:
    """The robot spec with the tracker's gain overrides and contact sensors added to its MJCF."""

    def __init__(self, spec, kp, kd, feet_bodies: list[str], bad_bodies: list[str], scene=None):
        self._spec, self._feet, self._bad, self._scene = spec, feet_bodies, bad_bodies, scene
        n = spec.num_joints
        self.kp = spec.kp if kp is None else np.full(n, float(kp))
        self.kd = spec.kd if kd is None else np.full(n, float(kd))

    def __getattr__(self, name):
        return getattr(self._spec, name)

    def mjcf(self):
        root = self._spec.mjcf()
        for i, b in enumerate(self._feet + self._bad):
            root.sensor.add("contact", name=f"xm_contact_{i}", body1=root.find("body", b), data="found force",
                            reduce="netforce")
        if self._scene is not None:
            self._scene(root)
        return root


@dataclass
class State:
    """Current state of the N worlds (float32 torch, base frame ``_b``, heading frame ``_h``, world ``_w``)."""

    root_pos: torch.Tensor
    root_quat: torch.Tensor
    root_rot: torch.Tensor              # R(root_quat) [N, 3, 3]; R.T v = v @ R
    lin_vel_w: torch.Tensor
    lin_vel_b: torch.Tensor
    ang_vel_b: torch.Tensor
    gravity_b: torch.Tensor
    q: torch.Tensor
    qd: torch.Tensor
    qd_prev: torch.Tensor
    torque: torch.Tensor
    body_pos_w: torch.Tensor
    points_w: torch.Tensor
    points_h: torch.Tensor
    points_vel_w: torch.Tensor
    points_vel_prev_w: torch.Tensor
    feet_contact: torch.Tensor
    feet_contact_prev: torch.Tensor
    feet_force: torch.Tensor
    bad_contact: torch.Tensor
    action: torch.Tensor
    action_prev: torch.Tensor
    action_prev2: torch.Tensor


class _torch_threads:
    """Run the env's small [N, ...] tensor ops on ``n`` torch threads (1 by default: intra-op threading of
    tiny ops costs more than it saves, badly so on a loaded machine) and restore the caller's setting."""

    def __init__(self, n: int):
        self.n = n

    def __enter__(self):
        self.old = torch.get_num_threads()
        if self.n and self.n != self.old:
            torch.set_num_threads(self.n)

    def __exit__(self, *exc):
        if self.n and self.n != self.old:
            torch.set_num_threads(self.old)


def _cols(index) -> slice | torch.Tensor:
    """A slice when ``index`` is a contiguous ascending run (a view, no gather), else a LongTensor."""
    idx = np.asarray(index, dtype=np.int64).reshape(-1)
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return torch.as_tensor(idx)


def _take(x: torch.Tensor, cols, dim: int = 1) -> torch.Tensor:
    if isinstance(cols, slice):
        return x[(slice(None),) * dim + (cols,)]
    return x.index_select(dim, cols)


class TrackingEnv(EnvBase):
    """N worlds tracking references of one robot; see the module docstring.

    Args:
        cfg: the recipe's tracker config.
        clips: reference clips (default: ``cfg.references``' training split).
        num_envs: N (default ``cfg.env.num_envs``).
        seed: RNG seed (reference sampling, noise, randomisation).
    """

    batch_locked = True

    def __init__(self, cfg: TrackConfig, clips=None, num_envs: int | None = None, seed: int = 0, device: str = "cpu"):
        from xmorph.plugins import load_env_plugins, load_plugins
        from xmorph.sim.model import build_model
        from xmorph.spec import load_robot

        load_env_plugins()  # user terms: $XMORPH_PLUGINS, and those the config was built with (spawned
        load_plugins(getattr(cfg, "plugins", []), file=cfg.file or "<track config>", key="track plugins")  # workers, checkpoints)

        n_env = int(num_envs or cfg.env.num_envs)
        super().__init__(device=device, batch_size=torch.Size([n_env]))
        self.cfg, self.N = cfg, n_env
        spec = load_robot(cfg.robot)
        if spec.fixed_base:
            raise ValueError(f"{spec.name} has a fixed base: the tracking env needs a floating-base robot")
        self.spec = spec
        robot = spec.robot_model
        body_names = [robot.body(i).name for i in range(robot.nbody)]
        feet_bodies = []
        for f in spec.feet:
            feet_bodies.append(robot.body(robot.site_bodyid[robot.site(f).id]).name if _has(robot, "site", f) else f)
        bad = [b for b in body_names if b != "world" and any(re.fullmatch(p, b) for p in cfg.env.undesired_contact_bodies)]
        self.feet_bodies, self.bad_bodies = feet_bodies, bad
        tspec = _TrackingSpec(spec, cfg.env.kp, cfg.env.kd, feet_bodies, bad, scene=self.build_scene)
        self.robot = build_model(tspec)
        m = self.robot.model
        if cfg.env.joint_damping is not None:
            m.dof_damping[self.robot.dof_index] = float(cfg.env.joint_damping)
        self.model = m
        self.control_dt = spec.sim_dt * spec.decimation
        self.decimation = spec.decimation
        threads = cfg.env.threads or os.cpu_count() or 1
        self.batch = Batch(m, n_env, nthread=max(1, min(threads, n_env)))
        b = self.batch
        # outputs must be bound before the first call to be filled in
        self._sensordata, self._actuator_force = b.bind("sensordata"), b.bind("actuator_force")
        self._xpos, self._site_xpos = b.bind("xpos"), b.bind("site_xpos")
        self._qpos, self._qvel, self._ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("ctrl")
        self._xfrc = b.bind("xfrc_applied")
        with warnings.catch_warnings():        # read-only outputs: torch views, never written through
            warnings.simplefilter("ignore", UserWarning)
            self._t = {k: torch.from_numpy(getattr(self, "_" + k)) for k in
                       ("qpos", "qvel", "ctrl", "xpos", "site_xpos", "sensordata", "actuator_force")}
        self.root_body_id = m.body(spec.root_body).id
        rq = self.robot.root_qpos
        self.root_qpos = np.arange(rq.start, rq.stop)
        dof0 = m.jnt_dofadr[m.body_jntadr[self.root_body_id]]
        self.root_dof = np.arange(dof0, dof0 + 6)
        self.qpos_index, self.dof_index = self.robot.qpos_index, self.robot.dof_index
        self.act_index = self.robot.actuator_index
        self.body_ids = np.arange(1, m.nbody)
        self.point_kind = [("site", m.site(p).id) if _has(m, "site", p) else ("body", m.body(p).id) for p in spec.points]
        self.num_feet = len(spec.feet)
        self.foot_offsets = torch.as_tensor(foot_contact_offsets(spec), dtype=torch.float32)  # [K] m, point above sole
        self.ee_ids = [spec.points.index(p) for p in spec.end_effectors.values()] or list(range(self.num_feet))
        self.sensor_adr = np.array([m.sensor_adr[m.sensor(f"xm_contact_{i}").id] for i in range(len(feet_bodies) + len(bad))],
                                   dtype=np.int64)
        # per-step read plan: column selections of the bound arrays (slices where contiguous)
        ns = len(self.sensor_adr)
        self._sens_cols = torch.as_tensor(np.concatenate([self.sensor_adr] + [self.sensor_adr + 1 + k for k in range(3)]))
        self._ns = ns
        self._q_cols, self._qd_cols = _cols(self.qpos_index), _cols(self.dof_index)
        self._act_cols = _cols(self.act_index)
        self._r0, self._d0 = int(self.root_qpos[0]), int(self.root_dof[0])
        nb = m.nbody
        self._pt_cols = _cols([i if kind == "body" else nb + i for kind, i in self.point_kind])
        self._pts_sites_only = all(kind == "site" for kind, _ in self.point_kind)
        if self._pts_sites_only:
            self._pt_cols = _cols([i for _, i in self.point_kind])
        self.default_pose = torch.as_tensor(spec.default_pose, dtype=torch.float32)
        self.action_scale = torch.as_tensor(spec.action_scale, dtype=torch.float32)
        self.joint_limits = torch.as_tensor(spec.joint_limits, dtype=torch.float32)
        self.steps_done = 0                 # control steps of this env since training began (drives λ)
        self.prior_override: float | None = None
        # servo stiffness per world (the randomiser's kp_scale writes it) and the λ it is scaled by, Kp(1+λ)
        self.servo_kp = np.tile(m.actuator_gainprm[self.act_index, 0], (n_env, 1))
        self._servo_lambda = 0.0
        self._servo_prm: tuple[np.ndarray, np.ndarray] | None = None     # expanded (gainprm, biasprm), on first use
        self._joint_sel: dict = {}
        # references
        fps = 1.0 / self.control_dt
        if clips is None:
            clips, _ = load_references(cfg.references, spec, fps)
        self.library = ReferenceLibrary(clips, spec, fps)
        smp = cfg.env.sampling
        self.sampler = AdaptiveSampler(self.library, bin_s=smp.get("bin_s", 1.0), uniform_ratio=smp.get("uniform_ratio", 0.1),
                                       alpha=smp.get("alpha", 0.01))
        self.max_steps = int(round(cfg.env.episode_s / self.control_dt))
        self.clip = torch.zeros(n_env, dtype=torch.long)
        self.t = torch.zeros(n_env, dtype=torch.long)
        self.ep_len = torch.zeros(n_env, dtype=torch.long)
        self._ref_cache: dict = {}
        self._ref_offsets: list[int] = []   # frame offsets the terms asked for (learned on the first step)
        self._ref_rows: dict[int, torch.Tensor] = {}
        self._ref_base = None
        self._reward_w = torch.tensor([t.weight for t in cfg.rewards], dtype=torch.float32)
        self.rng = torch.Generator().manual_seed(seed)
        self.np_rng = np.random.default_rng(seed)
        from xmorph.track.randomize import Randomizer

        self.randomizer = Randomizer(cfg.randomisation, self) if cfg.randomisation else None
        self.s: State | None = None
        with _torch_threads(cfg.env.torch_threads):
            self._full_reset()
            self._make_specs()

    # ------------------------------------------------------------------ helpers used by the terms
    def ref(self, key: str, offset: int = 0) -> torch.Tensor:
        """Reference ``key`` at frame ``t + offset`` of each world's clip, [N, ...].

        All offsets the terms use are gathered together, once per state: one row gather of the packed
        reference table [N, K, D]; each ``ref`` is then a view of it."""
        k = (key, offset)
        out = self._ref_cache.get(k)
        if out is None:
            rows = self._ref_rows.get(offset)
            if rows is None:
                rows = self._gather_rows(offset)
            out = self._ref_cache[k] = self.library.field(rows, key)
        return out

    def _gather_rows(self, offset: int) -> torch.Tensor:
        lib = self.library
        if self._ref_base is None:
            self._ref_base, self._ref_last = lib.offsets[self.clip], lib.lengths[self.clip] - 1
        if offset not in self._ref_offsets:
            self._ref_offsets.append(offset)
            if self._ref_rows:              # a new offset mid-state: gather it alone
                tt = torch.minimum((self.t + offset).clamp_min(0), self._ref_last)
                self._ref_rows[offset] = lib.table.index_select(0, self._ref_base + tt)
                return self._ref_rows[offset]
        offs = torch.tensor(self._ref_offsets)
        tt = torch.minimum((self.t.unsqueeze(1) + offs).clamp_min(0), self._ref_last.unsqueeze(1))      # [N, K]
        rows = lib.table.index_select(0, (self._ref_base.unsqueeze(1) + tt).reshape(-1)).view(self.N, len(offs), -1)
        self._ref_rows = {o: rows[:, i] for i, o in enumerate(self._ref_offsets)}
        return self._ref_rows[offset]

    def _invalidate_refs(self) -> None:
        self._ref_cache, self._ref_rows, self._ref_base = {}, {}, None

    def set_reference_window(self, library: ReferenceLibrary, t: int = 0) -> None:
        """Live streaming (``xmorph teleop``): every world tracks clip 0 of ``library`` (a short window of the
        stream) from its frame ``t``, so the next step's terms read frames ``t + 1 + offset``; the episode
        clock restarts (no timeout truncation)."""
        self.library = library
        self.clip.zero_()
        self.t.fill_(int(t))
        self.ep_len.zero_()
        self._invalidate_refs()

    @property
    def prior_scale(self) -> float:
        """APEX λ: the recipe schedule at PPO iteration ``steps_done // ppo.steps_per_env``, unless overridden
        (``prior_override = 0.0`` for evaluation / deployment). Counted by the env itself, so worker processes of
        a multi-process collector follow the same schedule, and saved in checkpoints (``steps_done``)."""
        return self.prior_at(self.steps_done // self.cfg.ppo.steps_per_env)

    def prior_at(self, iteration: int) -> float:
        """λ during PPO iteration ``iteration`` (0-based), or ``prior_override``: what the worlds of every worker
        process step with then, whichever env asks (a multi-process collector's own env never steps)."""
        from xmorph.track.config import prior_scale

        if self.prior_override is not None:
            return float(self.prior_override)
        return prior_scale(self.cfg.prior, iteration, self.cfg.ppo.steps_per_env)

    def servo_params(self) -> tuple[np.ndarray, np.ndarray]:
        """The per-world ``actuator_gainprm``, ``actuator_biasprm`` [N, nu, 10] (expanded on first use)."""
        if self._servo_prm is None:
            self._servo_prm = self.batch.expand("actuator_gainprm"), self.batch.expand("actuator_biasprm")
        return self._servo_prm

    def set_servo_kp(self, ids: np.ndarray | slice, kp: np.ndarray | None = None) -> None:
        """Set the servo stiffness of worlds ``ids`` to ``kp`` [n, joints] (N·m/rad; None: keep) and write
        Kp(1+λ) of the current prior into their servos."""
        if kp is not None:
            self.servo_kp[ids] = kp
        gain, bias = self.servo_params()
        k = self.servo_kp[ids] * (1.0 + self._servo_lambda)
        rows = ids if isinstance(ids, slice) else np.asarray(ids)[:, None]
        gain[rows, self.act_index, 0] = k
        bias[rows, self.act_index, 1] = -k

    def phase(self) -> torch.Tensor:
        return self.t.float() / (self.library.lengths[self.clip] - 1).clamp(min=1).float()

    def joint_ids(self, selector=None) -> torch.Tensor | slice:
        """Joint indices for ``selector``: None (all), or names / part names / regexes."""
        if selector is None:
            return slice(None)
        key = tuple(selector) if isinstance(selector, (list, tuple)) else (selector,)
        if key not in self._joint_sel:
            names = []
            for s in key:
                if s in self.spec.parts:
                    names += self.spec.parts[s]
                else:
                    hit = [j for j in self.spec.joint_names if re.fullmatch(s, j)]
                    if not hit:
                        raise ValueError(f"joint selector {s!r} matches no joint or part of {self.spec.name}")
                    names += hit
            self._joint_sel[key] = torch.tensor(sorted(set(self.spec.joint_index(names))))
        return self._joint_sel[key]

    # ------------------------------------------------------------------ scene hooks (task environments)
    def build_scene(self, root) -> None:
        """Add objects to the robot's MJCF ``root`` (a dm_control.mjcf RootElement) before it compiles; none here."""

    def place_scene(self, ids: np.ndarray) -> None:
        """Place the scene's objects in the reset worlds ``ids`` (before ``forward``); nothing here."""

    # ------------------------------------------------------------------ state
    def _read_state(self, reset: torch.Tensor | None) -> None:
        """Refresh ``self.s`` from the batch; ``reset`` [N] bool marks worlds whose history restarts (``None``
        after a control step: every world's history moves on by one step).

        Each bound output is converted once ([N, ...] float64 → float32, a torch view of the batch's memory
        in, one copy out); everything else is slices / one gather of those."""
        tt = self._t
        qpos, qvel = tt["qpos"].to(torch.float32), tt["qvel"].to(torch.float32)
        r0, d0, n = self._r0, self._d0, self.N
        rp, rq = qpos[:, r0:r0 + 3], qpos[:, r0 + 3:r0 + 7]
        rq = rq * (rq * rq).sum(-1, keepdim=True).clamp_min(1e-18).rsqrt()
        R = quat.matrix(rq)
        v_w, w_b = qvel[:, d0:d0 + 3], qvel[:, d0 + 3:d0 + 6]
        xpos = tt["xpos"].to(torch.float32)
        if self._pts_sites_only:
            pts = _take(tt["site_xpos"], self._pt_cols).to(torch.float32)
        else:
            pts = _take(torch.cat([xpos, tt["site_xpos"].to(torch.float32)], 1), self._pt_cols)
        rel = pts - rp.unsqueeze(1)
        hx, hy = R[:, 0, 0], R[:, 1, 0]                           # heading: the base x axis projected on the ground
        h = torch.sqrt(hx * hx + hy * hy).clamp_min(1e-9)
        c, si = (hx / h).unsqueeze(1), (hy / h).unsqueeze(1)
        px, py = rel[..., 0], rel[..., 1]
        pts_h = torch.stack([c * px + si * py, c * py - si * px, rel[..., 2]], -1)
        sd = tt["sensordata"].index_select(1, self._sens_cols).to(torch.float32)
        ns, k = self._ns, len(self.feet_bodies)
        f3 = sd[:, ns:].view(n, 3, ns)
        force = (f3 * f3).sum(1).sqrt()
        contact = (sd[:, :ns] > 0) & (force > self.cfg.env.contact_threshold)
        q, qd = _take(qpos, self._q_cols), _take(qvel, self._qd_cols)
        feet = contact[:, :k]
        prev = self.s
        s = State(root_pos=rp, root_quat=rq, root_rot=R, lin_vel_w=v_w, lin_vel_b=(v_w.unsqueeze(1) @ R).squeeze(1),
                  ang_vel_b=w_b, gravity_b=-R[:, 2], q=q, qd=qd, qd_prev=qd,
                  torque=_take(tt["actuator_force"], self._act_cols).to(torch.float32), body_pos_w=xpos[:, 1:],
                  points_w=pts, points_h=pts_h, points_vel_w=None, points_vel_prev_w=None, feet_contact=feet,
                  feet_contact_prev=feet, feet_force=force[:, :k], bad_contact=contact[:, k:], action=None, action_prev=None,
                  action_prev2=None)
        if prev is None:                              # full reset: history restarts everywhere
            zeros_a = torch.zeros(n, self.spec.num_joints)
            s.points_vel_w, s.points_vel_prev_w = torch.zeros_like(pts), torch.zeros_like(pts)
            s.action, s.action_prev, s.action_prev2 = zeros_a, zeros_a.clone(), zeros_a.clone()
        elif reset is None:                           # one control step later
            s.qd_prev, s.feet_contact_prev = prev.qd, prev.feet_contact
            s.points_vel_w = (pts - prev.points_w) * (1.0 / self.control_dt)
            s.points_vel_prev_w = prev.points_vel_w
            s.action, s.action_prev, s.action_prev2 = prev.action, prev.action_prev, prev.action_prev2
        else:                                         # partial reset: the other worlds' history is kept as it was
            r1, r2 = reset.view(n, 1), reset.view(n, 1, 1)
            s.qd_prev = torch.where(r1, qd, prev.qd_prev)
            s.feet_contact_prev = torch.where(r1, feet, prev.feet_contact_prev)
            s.points_vel_w = torch.where(r2, 0.0, prev.points_vel_w)
            s.points_vel_prev_w = torch.where(r2, 0.0, prev.points_vel_prev_w)
            s.action, s.action_prev, s.action_prev2 = (torch.where(r1, 0.0, prev.action), torch.where(r1, 0.0, prev.action_prev),
                                                       torch.where(r1, 0.0, prev.action_prev2))
        self.s = s
        self._invalidate_refs()

    def _place(self, ids: np.ndarray) -> None:
        """Reference-state initialisation (with noise) of worlds ``ids``."""
        n = len(ids)
        idt = torch.as_tensor(ids)
        clip, t = self.sampler.sample(n, self.rng)
        self.clip[idt], self.t[idt], self.ep_len[idt] = clip, t, 0
        lib, g = self.library.data, self.library.index(clip, t)
        noise = self.cfg.env.init_noise

        def u(shape, amp):
            return (torch.rand(shape, generator=self.rng) * 2 - 1) * float(amp)

        pos = lib["root_pos"][g] + u((n, 3), noise.get("root_pos", 0.0)) * torch.tensor([1.0, 1.0, 0.5])
        dyaw = u((n,), noise.get("root_yaw", 0.0))
        rot = quat.mul(torch.stack([torch.cos(dyaw / 2), 0 * dyaw, 0 * dyaw, torch.sin(dyaw / 2)], -1), lib["root_quat"][g])
        lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
        q = torch.minimum(torch.maximum(lib["joint_pos"][g] + u((n, self.spec.num_joints), noise.get("joint_pos", 0.0)), lo), hi)
        qd = lib["joint_vel"][g] + u((n, self.spec.num_joints), noise.get("joint_vel", 0.0))
        v_w = lib["lin_vel_w"][g] + u((n, 3), noise.get("root_vel", 0.0))
        w_b = quat.rotate_inv(rot, lib["ang_vel_w"][g]) + u((n, 3), noise.get("root_vel", 0.0))
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE.value)
        qpos = self._qpos
        qpos[np.ix_(ids, self.root_qpos)] = torch.cat([pos, rot], -1).double().numpy()
        qpos[np.ix_(ids, self.qpos_index)] = q.double().numpy()
        qvel = self._qvel
        qvel[np.ix_(ids, self.root_dof)] = torch.cat([v_w, w_b], -1).double().numpy()
        qvel[np.ix_(ids, self.dof_index)] = qd.double().numpy()
        self._ctrl[np.ix_(ids, self.act_index)] = q.double().numpy()
        if self.randomizer is not None:
            self.randomizer.on_reset(ids)
        self.place_scene(ids)
        self.batch.forward(ids)

    def _full_reset(self) -> None:
        self._place(np.arange(self.N))
        self.s = None
        self._read_state(None)

    # ------------------------------------------------------------------ TorchRL API
    def _observations(self, finite: bool = False) -> dict[str, torch.Tensor]:
        """The observation groups (+ the ``joint_err`` / ``vel_err`` diagnostics); ``finite``: NaN/inf → 0."""
        out = {}
        noisy = self.cfg.env.observation_noise
        for group, key in (("policy", "observation"), ("privileged", "privileged")):
            parts = []
            for term in self.cfg.observations[group]:
                x = T.OBSERVATIONS[term.term](self, **term.params)
                if noisy and group == "policy" and term.noise > 0:
                    x = x + (torch.rand(x.shape, generator=self.rng) * 2 - 1) * term.noise
                parts.append(x)
            x = torch.cat(parts, -1).float() if parts else torch.zeros(self.N, 0)
            out[key] = torch.nan_to_num_(x, nan=0.0, posinf=0.0, neginf=0.0) if finite else x
        q_ref, v_ref = self.ref("joint_pos"), self.ref("lin_vel_b")
        out["joint_err"] = (self.s.q - q_ref).abs().mean(-1, keepdim=True)
        dv = self.s.lin_vel_b[:, :2] - v_ref[:, :2]
        out["vel_err"] = (dv * dv).sum(-1, keepdim=True).sqrt()
        if finite:
            out["joint_err"] = torch.nan_to_num_(out["joint_err"], nan=0.0, posinf=0.0, neginf=0.0)
            out["vel_err"] = torch.nan_to_num_(out["vel_err"], nan=0.0, posinf=0.0, neginf=0.0)
        return out

    def _terminations(self, failed: torch.Tensor) -> torch.Tensor:
        terminated = failed | ~torch.isfinite(self.s.q).all(-1) | ~torch.isfinite(self.s.root_pos).all(-1)
        for term in self.cfg.terminations:
            terminated |= T.TERMINATIONS[term.term](self, **term.params)
        return terminated

    def _rewards(self) -> torch.Tensor:
        """Σ weight · dt · term, all terms stacked and weighted in one product."""
        if not self.cfg.rewards:
            return torch.zeros(self.N)
        vals = torch.stack([T.REWARDS[t.term](self, **t.params).float() for t in self.cfg.rewards], -1)
        dt = self.control_dt if self.cfg.env.reward_dt_scale else 1.0
        return vals @ (self._reward_w * dt)

    def _make_specs(self) -> None:
        obs = self._observations()
        n = self.N
        self.observation_spec = Composite(
            {k: Unbounded(shape=(n, v.shape[-1]), dtype=torch.float32) for k, v in obs.items()}, shape=(n,))
        clip = self.cfg.env.action_clip
        self.action_spec = Bounded(low=-clip, high=clip, shape=(n, self.spec.num_joints), dtype=torch.float32)
        self.reward_spec = Unbounded(shape=(n, 1), dtype=torch.float32)
        self.done_spec = Composite(
            done=Categorical(2, shape=(n, 1), dtype=torch.bool), terminated=Categorical(2, shape=(n, 1), dtype=torch.bool),
            truncated=Categorical(2, shape=(n, 1), dtype=torch.bool), shape=(n,))

    # the public entry points run entirely (TorchRL's own bookkeeping too: the partial-reset merge is a
    # torch.where per key) on the env's torch threads; intra-op threads on tiny tensors cost far more than
    # they save, above all on a loaded machine
    def step(self, tensordict: TensorDictBase) -> TensorDictBase:
        with _torch_threads(self.cfg.env.torch_threads):
            return super().step(tensordict)

    def reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        with _torch_threads(self.cfg.env.torch_threads):
            return super().reset(tensordict, **kwargs)

    def step_and_maybe_reset(self, tensordict: TensorDictBase) -> tuple[TensorDictBase, TensorDictBase]:
        with _torch_threads(self.cfg.env.torch_threads):
            return super().step_and_maybe_reset(tensordict)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        with _torch_threads(self.cfg.env.torch_threads):
            return self._reset_impl(tensordict)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        with _torch_threads(self.cfg.env.torch_threads):
            return self._step_impl(tensordict)

    def _reset_impl(self, tensordict: TensorDictBase | None) -> TensorDictBase:
        mask = None
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict.get("_reset").reshape(self.N)
        if mask is None or bool(mask.all()):
            self._full_reset()
        else:
            ids = np.flatnonzero(mask.numpy())
            if len(ids):
                self._place(ids)
                self._read_state(mask)
        obs = self._observations(finite=True)
        false = torch.zeros(self.N, 1, dtype=torch.bool)
        return TensorDict({**obs, "done": false, "terminated": false.clone(), "truncated": false.clone()},
                          batch_size=self.batch_size)

    def _step_impl(self, tensordict: TensorDictBase) -> TensorDictBase:
        clip = self.cfg.env.action_clip
        a = tensordict.get("action").float().clamp(-clip, clip)
        s = self.s
        s.action_prev2, s.action_prev, s.action = s.action_prev, s.action, a
        q_next = self.ref("joint_pos", 1)
        lam = self.prior_scale
        if lam != self._servo_lambda:            # once per PPO iteration at most
            self._servo_lambda = lam
            self.set_servo_kp(slice(None))
        offset = q_next if self.cfg.env.action_offset == "reference" else self.default_pose
        target = torch.addcmul(offset, self.action_scale, a)
        if lam:                                  # c = (q0 + s·a + λ q̂)/(1+λ), servo stiffness Kp(1+λ)
            target = target.add_(q_next, alpha=lam).mul_(1.0 / (1.0 + lam))
        ctrl = self._t["ctrl"]
        if isinstance(self._act_cols, slice):
            ctrl[:, self._act_cols] = target
        else:
            ctrl.index_copy_(1, self._act_cols, target.double())
        if self.randomizer is not None:
            self.randomizer.before_step()
        failed = torch.zeros(self.N, dtype=torch.bool)
        try:
            self.batch.step(nstep=self.decimation, stage=mujoco.mjtStage.mjSTAGE_POS.value)
        except SimulationError as err:       # unstable worlds keep their old state: end their episodes
            failed[torch.as_tensor(err.ids, dtype=torch.long)] = True
        self.t += 1
        self.ep_len += 1
        self.steps_done += 1
        self._read_state(None)
        reward = self._rewards()
        terminated = self._terminations(failed)
        truncated = ((self.t >= self.library.lengths[self.clip] - 1) | (self.ep_len >= self.max_steps)) & ~terminated
        done = terminated | truncated
        if bool(done.any()):
            self.sampler.update(self.clip, self.t, terminated, done)
        obs = self._observations(finite=True)
        reward = torch.nan_to_num_(reward, nan=0.0, posinf=0.0, neginf=0.0)
        done = done.unsqueeze(-1)
        return TensorDict({**obs, "reward": reward.unsqueeze(-1), "done": done, "terminated": terminated.unsqueeze(-1),
                           "truncated": truncated.unsqueeze(-1)}, batch_size=self.batch_size)

    def _set_seed(self, seed: int | None) -> None:
        seed = 0 if seed is None else int(seed)
        self.rng = torch.Generator().manual_seed(seed)
        self.np_rng = np.random.default_rng(seed)

    # ------------------------------------------------------------------ checkpointable extras
    def extra_state(self) -> dict:
        return {"steps_done": self.steps_done, "sampler": self.sampler.state_dict()}

    def load_extra_state(self, state: dict) -> None:
        self.steps_done = int(state.get("steps_done", self.steps_done))
        if "sampler" in state:
            self.sampler.load_state_dict(state["sampler"])


def _has(model: mujoco.MjModel, kind: str, name: str) -> bool:
    try:
        getattr(model, kind)(name)
        return True
    except KeyError:
        return False


def episode_seconds(env: TrackingEnv) -> float:
    return env.max_steps * env.control_dt if math.isfinite(env.max_steps) else float("inf")
