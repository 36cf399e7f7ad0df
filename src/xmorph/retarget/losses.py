"""Retargeter losses (paper §3.2, Appendix B; constants from the authors' code), as plain functions and a
TorchRL-style :class:`RetargetLoss` returning a TensorDict of weighted ``loss_*`` terms.

Units: positions m, velocities m/s, yaw rates rad/s, angles rad; features are normalised per robot
unless a function says otherwise. Every function averages over all leading dimensions.
"""

from __future__ import annotations

from typing import Callable

import torch
from pytorch_kinematics.transforms import quaternion_to_matrix
from tensordict import TensorDict
from torch import nn
from torchrl.objectives import LossModule

from xmorph.errors import XMorphError
from xmorph.motion.contact_terms import grounding, scuffing, skating, support
from xmorph.motion.features import integrate_root
from xmorph.retarget.config import LossConfig
from xmorph.retarget.modules import RetargetNet

LOSS_KEYS = ("loss_rec", "loss_adv", "loss_cycle_latent", "loss_cycle_fk", "loss_cycle_motion", "loss_retar_vel",
             "loss_retar_yaw", "loss_retar_height", "loss_joint_limits", "loss_skating", "loss_grounding", "loss_scuffing",
             "loss_support", "loss_ee", "loss_ee_direction", "loss_gait_sync", "loss_swing")

# User loss terms (plug-ins): name → fn(loss_module, batch) -> scalar tensor, weighted by the recipe's
# ``retarget.loss.extra: {name: weight}`` and logged as ``loss_<name>``. ``batch`` is the source → target
# pass, a TensorDict [B, T]: ("source", "features") the source clip's raw (denormalised) features
# [q | v_local | ω_z | (z)], ("source", "points") its root-frame FK points [B, T, P, 3] (m, ``net.fk["source"].names``),
# and the same for the retargeted ("target", …). Gradients flow through the target entries.
EXTRA_LOSSES: dict[str, Callable] = {}


def retarget_loss(fn=None, *, name: str | None = None):
    """Register a user loss term (decorator; ``name`` defaults to the function's): see :data:`EXTRA_LOSSES`."""
    if fn is None:
        return lambda f: retarget_loss(f, name=name)
    EXTRA_LOSSES[name or fn.__name__] = fn
    return fn


# ---------------------------------------------------------------------------------------------- functions
def mse(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return (a - b).pow(2).mean()


def reconstruction_loss(pred: torch.Tensor, target: torch.Tensor, pos_pred: torch.Tensor | None = None,
                        pos_target: torch.Tensor | None = None) -> torch.Tensor:
    """MSE of normalised features [..., C], plus the MSE of FK positions [..., F, 3] (m²) if given."""
    loss = mse(pred, target)
    if pos_pred is not None:
        loss = loss + mse(pos_pred, pos_target)
    return loss


def lsgan_generator_loss(score_fake: torch.Tensor) -> torch.Tensor:
    """LSGAN generator term: mean (D(fake) − 1)²; zero when the discriminator scores fakes as real."""
    return (score_fake - 1.0).pow(2).mean()


def lsgan_discriminator_loss(score_real: torch.Tensor, score_fake: torch.Tensor) -> torch.Tensor:
    """LSGAN discriminator term: ½[mean (D(real) − 1)² + mean D(fake)²]; zero for a perfect discriminator."""
    return 0.5 * ((score_real - 1.0).pow(2).mean() + score_fake.pow(2).mean())


def mapped_speed(speed: torch.Tensor, vmax_from: float, vmax_to: float, deadzone: float) -> torch.Tensor:
    """The authors' velocity mapping as a target speed: below ``deadzone`` the speed is kept; above it
    (s − dz)/(vmax_from − dz), clamped to [0, 1], is mapped onto the same fraction of (vmax_to − dz)."""
    span_from = max(vmax_from - deadzone, 1e-3)
    frac = ((speed - deadzone) / span_from).clamp(0.0, 1.0)
    return torch.where(speed <= deadzone, speed, deadzone + frac * max(vmax_to - deadzone, 0.0))


def retarget_velocity_loss(v_dst: torch.Tensor, v_src: torch.Tensor, vmax_src: float = 1.0, vmax_dst: float = 1.0,
                           deadzone: float = 0.0) -> torch.Tensor:
    """Root-velocity matching, v [..., 3] in the local heading frame (m/s): the horizontal velocity must
    point the source's way at the mapped speed (:func:`mapped_speed`); z is matched directly (the
    authors' ``retar_vel_map_z: false``). Zero when v_dst is exactly the mapped source velocity."""
    speed = v_src[..., :2].norm(dim=-1, keepdim=True)
    direction = v_src[..., :2] / speed.clamp(min=1e-6)
    want = direction * mapped_speed(speed, vmax_src, vmax_dst, deadzone)
    return mse(v_dst[..., :2], want.detach()) + mse(v_dst[..., 2], v_src[..., 2].detach())


def retarget_yaw_loss(yaw_dst: torch.Tensor, yaw_src: torch.Tensor, scale: float = 1.0) -> torch.Tensor:
    """Yaw-rate matching (rad/s): MSE of ω_dst − scale·ω_src; zero when the target turns ``scale`` times as fast."""
    return mse(yaw_dst, scale * yaw_src.detach())


def retarget_height_loss(z_dst: torch.Tensor, z_src: torch.Tensor, nominal_dst: float, nominal_src: float) -> torch.Tensor:
    """Root-height matching, heights z (m): MSE of z_dst/nominal_dst − z_src/nominal_src, each as a fraction of its
    robot's nominal base height, so a human squatting to 86 % of standing height lowers the target to 86 % of its
    own. Zero when the two fractions agree."""
    return mse(z_dst / nominal_dst, (z_src / nominal_src).detach())


def joint_limit_loss(joint_pos: torch.Tensor, limits: torch.Tensor, threshold: float = 0.85) -> torch.Tensor:
    """Soft joint limits: with u = (q − lower)/(upper − lower), the mean of relu(|u − ½| − threshold/2)²;
    zero while every joint stays inside the central ``threshold`` fraction of its range."""
    lo, hi = limits[..., 0], limits[..., 1]
    u = (joint_pos - lo) / (hi - lo).clamp(min=1e-6)
    return torch.relu((u - 0.5).abs() - threshold / 2).pow(2).mean()


def soft_contact(height: torch.Tensor, margin: float) -> torch.Tensor:
    """Contact weight [..., T, F] of foot heights [..., T, F] above the ground (m): exp(−(max(h, 0)/σ)²),
    σ = max(margin, 1e-3), then one [¼, ½, ¼] pass over time (edge-replicated), clamped to [0, 1]."""
    sigma = max(margin, 1e-3)
    c = torch.exp(-(height.clamp(min=0.0) / sigma) ** 2)
    if c.shape[-2] >= 2:
        prev = torch.cat([c[..., :1, :], c[..., :-1, :]], dim=-2)
        nxt = torch.cat([c[..., 1:, :], c[..., -1:, :]], dim=-2)
        c = 0.25 * prev + 0.5 * c + 0.25 * nxt
    return c.clamp(0.0, 1.0)


def frame_speed(foot_pos: torch.Tensor, fps: float) -> torch.Tensor:
    """Horizontal speed [..., T, F] (m/s) of points [..., T, F, 3]: the mean of the steps into and out of each
    frame (one-sided at the two ends)."""
    step = (foot_pos[..., 1:, :, :2] - foot_pos[..., :-1, :, :2]).norm(dim=-1) * fps
    if step.shape[-2] == 0:
        return torch.zeros_like(foot_pos[..., 0])
    into = torch.cat([step[..., :1, :], step], dim=-2)
    out = torch.cat([step, step[..., -1:, :]], dim=-2)
    return 0.5 * (into + out)


def planted_weight(height: torch.Tensor, speed: torch.Tensor, margin: float, contact_speed: float) -> torch.Tensor:
    """Per-foot contact of a target foot from its own height and speed [..., T, F]:
    :func:`soft_contact` (height) × exp(−(u/u_c)²), u_c = max(contact_speed, 1e-3) m/s — 1 for a foot that is
    low and still (planted), ≈ 0 for a swinging or lifted foot."""
    return soft_contact(height, margin) * torch.exp(-(speed / max(contact_speed, 1e-3)) ** 2)


def support_weight(height: torch.Tensor, planted: torch.Tensor) -> torch.Tensor:
    """Grounding weight [..., T, F]: max(planted, lowest), where lowest is 1 for the lowest foot of each frame —
    every planted foot, and at least the lowest one, must be on the ground (so the target cannot float)."""
    lowest = torch.nn.functional.one_hot(height.argmin(-1), height.shape[-1]).to(planted.dtype)
    return torch.maximum(planted, lowest)


def ee_displacement(pos: torch.Tensor, ref_frames: int) -> torch.Tensor:
    """EE positions [..., T, E, 3] minus their mean over the first ``ref_frames`` frames (at least one)."""
    k = max(1, min(ref_frames, pos.shape[-3]))
    return pos - pos[..., :k, :, :].mean(-3, keepdim=True)


def ee_displacement_loss(pos_dst: torch.Tensor, pos_src: torch.Tensor, ref_frames: int = 5) -> torch.Tensor:
    """End-effector matching, mode ``disp``: positions [..., T, E, 3] (root frame, m) minus their mean over
    the first ``ref_frames`` frames must agree. Zero when the target EEs move like the source EEs."""
    return mse(ee_displacement(pos_dst, ref_frames), ee_displacement(pos_src, ref_frames).detach())


def ee_direction_loss(pos_dst: torch.Tensor, pos_src: torch.Tensor, ref_frames: int = 5,
                      min_rms: float = 0.01) -> torch.Tensor:
    """End-effector direction: 1 − cosine of each target EE's displacement path and its source's (positions
    [..., T, E, 3], root frame, m; displacements as :func:`ee_displacement_loss`, each path flattened over T × 3),
    averaged over windows and EEs weighted by the source path's RMS, so a hand that barely moves counts little.

    Scale-free, unlike the displacement MSE: a Go2 paw cannot rise as far as a G1 hand, and a small paw moving
    against the hand costs the MSE little — here it costs 2, a paw moving with the hand 0. The target RMS is
    floored at ``min_rms`` (m) so a still paw gets a bounded gradient. Zero exactly when every moving source EE
    path is a positive multiple of its target's."""
    d_dst = ee_displacement(pos_dst, ref_frames).transpose(-3, -2).flatten(-2)                    # [..., E, 3T]
    d_src = ee_displacement(pos_src, ref_frames).transpose(-3, -2).flatten(-2).detach()
    n = d_src.shape[-1] / 3
    rms_src = (d_src.square().sum(-1) / n).sqrt()
    rms_dst = (d_dst.square().sum(-1) / n).clamp_min(min_rms ** 2).sqrt()      # clamp first: no 0 · ∞ gradient
    cos = (d_dst * d_src).sum(-1) / n / (rms_src.clamp_min(1e-9) * rms_dst)
    weight = rms_src / rms_src.sum().clamp_min(1e-9)
    return (weight * (1.0 - cos)).sum()


def balanced_partitions(k: int) -> torch.Tensor:
    """The ways to split k feet into two equal groups, as ±1 rows [P, k] (first foot always +1; k odd: the
    larger group +1): k = 4 → the trot, pace and bound pairings; k = 6 → 10 splits, the tripods among them."""
    from itertools import combinations

    rows = []
    for plus in combinations(range(1, k), (k + 1) // 2 - 1):
        row = -torch.ones(k)
        row[[0, *plus]] = 1.0
        rows.append(row)
    return torch.stack(rows)


def _stepping_signals(h: torch.Tensor) -> torch.Tensor:
    """Heights [B, T, K] → one stepping signal per balanced split [B, T, P]: the mean height of one half of the
    feet minus the other half's, centred over the window."""
    k = h.shape[-1]
    return (h - h.mean(-2, keepdim=True)) @ balanced_partitions(k).to(h).T / (k / 2)


def gait_sync_loss(h_dst: torch.Tensor, h_src: torch.Tensor, min_rms: float = 0.005) -> torch.Tensor:
    """Gait timing: 1 − the best |cosine| between the source's stepping signal and the target's, per window.

    ``h_*`` [B, T, K]: contact-point heights in the root frame (m). A stepping signal is the mean height of one
    half of the feet minus the other half (common motion cancels), centred over the window. The source's is
    its strongest split (for a human: left vs right foot), the target may step in any split (trot, pace,
    bound, tripod…), either sign. Windows are weighted by the source signal's RMS, so standing counts little;
    the target RMS is floored at ``min_rms`` (m). Zero when some target split rises and falls exactly in time
    with the source's steps (same frequency and phase, or anti-phase)."""
    a = _stepping_signals(h_src.detach())                                                    # [B, T, Ps]
    rms_a = a.square().mean(-2).sqrt()                                                       # [B, Ps]
    best = rms_a.argmax(-1, keepdim=True)
    a, rms_a = a.gather(-1, best.unsqueeze(-2).expand(*a.shape[:-1], 1)), rms_a.gather(-1, best)   # [B, T, 1], [B, 1]
    b = _stepping_signals(h_dst)                                                             # [B, T, Pt]
    rms_b = b.square().mean(-2).clamp_min(min_rms ** 2).sqrt()
    cos = (a * b).mean(-2) / (rms_a.clamp_min(1e-9) * rms_b)                                 # [B, Pt]
    weight = rms_a[..., 0] / rms_a.sum().clamp_min(1e-9)
    return (weight * (1.0 - cos.abs().amax(-1))).sum()


def path_rms(pos: torch.Tensor, soft_floor: float = 0.0) -> torch.Tensor:
    """RMS distance [..., K] (m) of each point's path [..., T, K, 3] from its own mean over the window, as
    sqrt(mean square + ``soft_floor``²): a nearly still point keeps a bounded, non-zero gradient."""
    return ((pos - pos.mean(-3, keepdim=True)).square().sum(-1).mean(-2) + soft_floor ** 2).sqrt()


def swing_amplitude_loss(pos_dst: torch.Tensor, pos_src: torch.Tensor, scale: float,
                         min_rms: float = 0.001) -> torch.Tensor:
    """Leg-swing amplitude: each target contact point's path should be ``scale`` times as large as the source's.

    ``pos_*`` [B, T, K, 3]: contact points in the root frame (m). The source's amplitude is the mean over its
    points of :func:`path_rms` (a walking human's feet: 6–11 cm); the loss is the squared relative error
    (rms_dst / (scale · rms_src) − 1)², averaged over the target's points, windows weighted by the source's
    amplitude (standing counts little). The target's amplitude is softly floored and the goal floored at
``min_rms`` (m). Scale-aware, unlike
    :func:`gait_sync_loss`, which asks only for the timing: a target stepping in time with 1 mm strides costs
    it nothing, and costs this ≈ 1. Zero when every target point moves ``scale`` times as far as the source's
    points do on average."""
    rms_src = path_rms(pos_src.detach()).mean(-1)                                             # [B]
    rms_dst = path_rms(pos_dst, min_rms)                                                      # [B, K]
    goal = (scale * rms_src).clamp_min(min_rms)
    weight = rms_src / rms_src.sum().clamp_min(1e-9)
    return (weight * (rms_dst / goal[..., None] - 1.0).square().mean(-1)).sum()


# ---------------------------------------------------------------------------------------------- module
class RetargetLoss(LossModule):
    """All generator losses of one training step, both directions (source→target and target→source).

    Input TensorDict (batch size ``[]``; the two batches are unpaired and may differ in size):
        ``("source", "features")`` [Bs, T, C_s], ``("target", "features")`` [Bt, T, C_t], normalised
        (:meth:`RetargetNet.feature_layout`; C = n + 4, + 1 with the root-height channel).
    Output TensorDict: the weighted terms :data:`LOSS_KEYS` (scalars), plus the detached fakes
    ``("fake", side)`` used by :meth:`discriminator_loss`. Physics (skating, grounding, scuffing, support) and EE terms
    act on the retargeted source→target motion, as in the paper.

    Args:
        net: the :class:`RetargetNet`.
        cfg: the loss weights.
        fps: frame rate of the features (Hz).
        vmax: {side: speed (m/s) at the configured percentile of that robot's training data}.
    """

    def __init__(self, net: RetargetNet, cfg: LossConfig | None = None, fps: float = 30.0,
                 vmax: dict[str, float] | None = None):
        super().__init__()
        self.net, self.cfg, self.fps = net, cfg or LossConfig(), float(fps)
        self.vmax = dict(vmax or {"source": 1.0, "target": 1.0})
        for side in ("source", "target"):
            robot = net.robot(side)
            self.register_buffer(f"limits_{side}", torch.as_tensor(robot.joint_limits, dtype=torch.float32))
            # foot-point height when standing in the default pose: the "on the ground" reference
            with torch.no_grad():
                q = torch.as_tensor(robot.default_pose, dtype=torch.float32)
                pos = net.fk[side](q, torch.tensor([0.0, 0.0, robot.nominal_base_height]),
                                   torch.tensor([1.0, 0.0, 0.0, 0.0])).positions(net.contacts[side])
            self.register_buffer(f"clearance_{side}", pos[..., 2].clamp(min=0.0))
        # columns of the FK output holding each side's contact points and end effectors
        self._contact_idx = {s: [net.fk[s].names.index(c) for c in net.contacts[s]] for s in ("source", "target")}
        self._ee_idx = {s: [net.fk[s].names.index(e) for e in net.ees[s]] for s in ("source", "target")}
        # leg-swing amplitude ratio: the speed mapping's, unless the recipe sets one
        self.swing_scale = self.cfg.swing_scale or self.vmax["target"] / max(self.vmax["source"], 1e-6)
        if self.cfg.gait_sync and min(len(net.contacts["source"]), len(net.contacts["target"])) < 2:
            raise XMorphError("retarget loss.gait_sync needs at least 2 contact points on each robot (the task "
                              "spec's contacts: source / target) — set it to 0 for this task")

    @property
    def loss_keys(self) -> tuple[str, ...]:
        """The generator terms this module returns: :data:`LOSS_KEYS` and ``loss_<name>`` of each extra term."""
        return (*LOSS_KEYS, *(f"loss_{name}" for name in self.cfg.extra))

    def _split(self, side: str, raw: torch.Tensor):
        n = self.net.robot(side).num_joints
        return raw[..., :n], raw[..., n: n + 3], raw[..., n + 3]

    def world_points(self, side: str, raw: torch.Tensor, local: torch.Tensor) -> torch.Tensor:
        """World positions [B, T, F, 3] from root-frame positions ``local`` [B, T, F, 3] and the root integrated
        from raw features [B, T, C] (zero_nominal: the root starts at the nominal base height, ground z = 0)."""
        start = torch.tensor([0.0, 0.0, self.net.robot(side).nominal_base_height], dtype=raw.dtype)
        pos, quat = integrate_root(raw, self.fps, self.net.feature_layout(side), start_pos=start)
        return torch.einsum("btij,btfj->btfi", quaternion_to_matrix(quat), local) + pos[..., None, :]

    def forward(self, tensordict: TensorDict) -> TensorDict:
        net, cfg = self.net, self.cfg
        out = {k: torch.zeros(()) for k in LOSS_KEYS}
        passes = {}
        for a, b in (("source", "target"), ("target", "source")):
            x = tensordict[a, "features"]
            z = net.encode(a, x)
            fake = net.decode(b, z)
            z_cyc = net.encode(b, fake)
            passes[a] = dict(x=x, z=z, rec=net.decode(a, z), fake=fake, z_cyc=z_cyc, cyc=net.decode(a, z_cyc))
        # one FK call per robot: [input | reconstruction | cycle | fake from the other side]
        raw, pos = {}, {}
        for a, b in (("source", "target"), ("target", "source")):
            n = net.robot(a).num_joints
            r = {k: net.denormalize(a, passes[a][k]) for k in ("x", "rec", "cyc")}
            r["fake"] = net.denormalize(a, passes[b]["fake"])
            sizes = [r[k].shape[0] for k in ("x", "rec", "cyc", "fake")]
            local = net.local_fk(a, torch.cat([r[k][..., :n] for k in ("x", "rec", "cyc", "fake")]))
            raw[a], pos[a] = r, dict(zip(("x", "rec", "cyc", "fake"), local.split(sizes)))
        for a, b in (("source", "target"), ("target", "source")):
            p, n_a = passes[a], net.robot(a).num_joints
            pos_x = pos[a]["x"].detach()
            out["loss_rec"] = out["loss_rec"] + cfg.rec * reconstruction_loss(p["rec"], p["x"], pos[a]["rec"], pos_x)
            if cfg.adv:
                nb = len(net.body_names[b])
                n_b = net.robot(b).num_joints
                score = net.discriminators[b](pos[b]["fake"][..., :nb, :], raw[b]["fake"][..., n_b: n_b + 4])
                out["loss_adv"] = out["loss_adv"] + cfg.adv * lsgan_generator_loss(score)
            out["loss_cycle_latent"] = out["loss_cycle_latent"] + cfg.cycle_latent * mse(p["z_cyc"], p["z"])
            out["loss_cycle_motion"] = out["loss_cycle_motion"] + cfg.cycle_motion * mse(p["cyc"][..., :n_a],
                                                                                           p["x"][..., :n_a])
            out["loss_cycle_fk"] = out["loss_cycle_fk"] + cfg.cycle_fk * mse(pos[a]["cyc"], pos_x)
            q_f, v_f, w_f = self._split(b, raw[b]["fake"])
            _, v_x, w_x = self._split(a, raw[a]["x"])
            out["loss_retar_vel"] = out["loss_retar_vel"] + cfg.retar_vel * retarget_velocity_loss(
                v_f, v_x, self.vmax[a], self.vmax[b], cfg.vel_deadzone)
            scale = cfg.yaw_rate_scale if a == "source" else 1.0 / max(cfg.yaw_rate_scale, 1e-6)
            out["loss_retar_yaw"] = out["loss_retar_yaw"] + cfg.retar_yaw * retarget_yaw_loss(w_f, w_x, scale)
            if net.cfg.root_height:
                z_a, z_b = net.feature_layout(a).height_channel, net.feature_layout(b).height_channel
                out["loss_retar_height"] = out["loss_retar_height"] + cfg.retar_height * retarget_height_loss(
                    raw[b]["fake"][..., z_b].squeeze(-1), raw[a]["x"][..., z_a].squeeze(-1),
                    net.robot(b).nominal_base_height, net.robot(a).nominal_base_height)
            out["loss_joint_limits"] = out["loss_joint_limits"] + cfg.joint_limits * joint_limit_loss(
                q_f, getattr(self, f"limits_{b}"), cfg.joint_limit_threshold)
        out.update(self._physics(raw["source"]["x"], pos["source"]["x"], raw["target"]["fake"], pos["target"]["fake"]))
        if cfg.extra:
            batch = TensorDict({"source": {"features": raw["source"]["x"], "points": pos["source"]["x"]},
                                "target": {"features": raw["target"]["fake"], "points": pos["target"]["fake"]}},
                               batch_size=raw["source"]["x"].shape[:2])
            for name, weight in cfg.extra.items():
                out[f"loss_{name}"] = weight * EXTRA_LOSSES[name](self, batch)
        td = TensorDict(out, batch_size=[])
        td["fake"] = TensorDict({a: passes[b]["fake"].detach() for a, b in (("target", "source"), ("source", "target"))},
                                batch_size=[])
        # the discriminator inputs (FK body positions, root motion) of this pass, detached: the discriminator
        # step reuses them instead of running FK again
        disc = {}
        for side in ("source", "target"):
            nb, n = len(net.body_names[side]), net.robot(side).num_joints
            for kind, key in (("real", "x"), ("fake", "fake")):
                disc[f"{kind}_pos_{side}"] = pos[side][key][..., :nb, :].detach()
                disc[f"{kind}_root_{side}"] = raw[side][key][..., n: n + 4].detach()
        td["disc_in"] = TensorDict(disc, batch_size=[])
        return td

    def _physics(self, raw_src, local_src, raw_dst, local_dst) -> dict[str, torch.Tensor]:
        net, cfg = self.net, self.cfg
        terms = {k: torch.zeros(()) for k in ("loss_skating", "loss_grounding", "loss_scuffing", "loss_support", "loss_ee",
                                           "loss_ee_direction", "loss_gait_sync", "loss_swing")}
        contacts_src = local_src[..., self._contact_idx["source"], :]            # root frame [B, T, K, 3]
        contacts_dst = local_dst[..., self._contact_idx["target"], :]
        if cfg.skating or cfg.grounding or cfg.scuffing or cfg.support:
            with torch.no_grad():
                src_feet = self.world_points("source", raw_src, contacts_src)
                src_gate = soft_contact(src_feet[..., 2] - self.clearance_source, cfg.ground_margin).amax(-1)
            feet = self.world_points("target", raw_dst, contacts_dst)
            height = feet[..., 2] - self.clearance_target
            with torch.no_grad():
                dst_contact = soft_contact(height, cfg.ground_margin)
                if cfg.contact_gate == "source":  # the paper's rule: any source contact grounds every target foot
                    ground_w = src_gate[..., None].expand_as(height)
                elif cfg.contact_gate == "per_foot":  # each target foot by its own height and speed
                    planted = planted_weight(height, frame_speed(feet, self.fps), cfg.ground_margin,
                                             cfg.contact_speed)
                    ground_w = src_gate[..., None] * support_weight(height, planted)
                else:
                    raise XMorphError(f"retarget loss.contact_gate={cfg.contact_gate!r}: use 'per_foot' or 'source'")
            if cfg.skating:
                terms["loss_skating"] = cfg.skating * skating(feet, dst_contact * src_gate[..., None], self.fps)
            if cfg.grounding:
                terms["loss_grounding"] = cfg.grounding * grounding(height, ground_w)
            if cfg.scuffing:   # the target's own feet, whatever the source does
                terms["loss_scuffing"] = cfg.scuffing * scuffing(feet, height, cfg.ground_margin, self.fps)
            if cfg.support:    # some foot down whenever the source has one down
                terms["loss_support"] = cfg.support * support(height, src_gate)
        if cfg.gait_sync:
            terms["loss_gait_sync"] = cfg.gait_sync * gait_sync_loss(contacts_dst[..., 2], contacts_src[..., 2].detach())
        if cfg.swing:
            terms["loss_swing"] = cfg.swing * swing_amplitude_loss(contacts_dst, contacts_src, self.swing_scale)
        if (cfg.ee or cfg.ee_direction) and net.ees["target"]:
            src = local_src[..., self._ee_idx["source"], :].detach()
            dst = local_dst[..., self._ee_idx["target"], :]
            if cfg.ee:
                terms["loss_ee"] = cfg.ee * ee_displacement_loss(dst, src, cfg.ee_ref_frames)
            if cfg.ee_direction:
                terms["loss_ee_direction"] = cfg.ee_direction * ee_direction_loss(dst, src, cfg.ee_ref_frames)
        return terms

    def discriminator_loss(self, tensordict: TensorDict, losses: TensorDict) -> TensorDict:
        """``loss_disc``: LSGAN on real features of each side vs. the detached fakes in ``losses`` (their FK inputs
        ``losses["disc_in"]`` from :meth:`forward` when present, else recomputed from the features)."""
        total = torch.zeros(())
        for side in ("source", "target"):
            disc = self.net.discriminators[side]
            if "disc_in" in losses.keys():
                d = losses["disc_in"]
                real_in = d[f"real_pos_{side}"], d[f"real_root_{side}"]
                fake_in = d[f"fake_pos_{side}"], d[f"fake_root_{side}"]
            else:
                with torch.no_grad():
                    real_in = self.net.disc_inputs(side, tensordict[side, "features"])
                    fake_in = self.net.disc_inputs(side, losses["fake", side])
            total = total + lsgan_discriminator_loss(disc(*real_in), disc(*fake_in))
        return TensorDict({"loss_disc": self.cfg.adv * total}, batch_size=[])


def total_loss(losses: TensorDict) -> torch.Tensor:
    """Sum of the ``loss_*`` generator terms (the built-in and the extra ones)."""
    return sum(v for k, v in losses.items() if k.startswith("loss_"))


def generator_parameters(net: RetargetNet) -> list[nn.Parameter]:
    return [p for name, p in net.named_parameters() if not name.startswith("discriminators.")]
