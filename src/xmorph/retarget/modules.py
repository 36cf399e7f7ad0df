"""PAN-style body-part retargeting network (paper Appendix B), built from a TaskSpec with no robot-specific code.

Per side r ∈ {source (G1), target}: a skeleton encoder S^r, a motion encoder E^r, a motion decoder D^r
and a discriminator Disc^r. Shapes below: B batch, T frames (a multiple of 2**conv_layers), n joints of
that side, K shared parts (correspondences + ``root``), T' = T / 2**conv_layers.

TensorDict keys (see :func:`encoder_module` etc.; ``side`` is ``"source"`` or ``"target"``):

======================================  =====================  ==============================================
key                                     shape                  meaning
======================================  =====================  ==============================================
``(side, "features")``                  [B, T, C]              normalised features [q | v_local | ω_z | (z)]
``(side, "skeleton")``                  [B, n, 11]             morphology descriptor (:meth:`SideLayout.descriptor`)
``(side, "skeleton_embedding")``        [B, K, skeleton_dim]   e^r
``(side, "latent")``                    [B, T', K, latent_dim] z, the shared body-part latent sequence
``("retargeted", "features")``          [B, T, C_dst]          D^dst(E^src(m^src), e^dst), normalised for dst
``(side, "body_pos")``                  [B, T, nb, 3]          FK body positions in the root frame (m)
``(side, "root_motion")``               [B, T, 4]              v_local (m/s) and ω_z (rad/s), denormalised (the
                                                               discriminators never see the root height)
``(side, "score")``                     [B, T']                discriminator output (LSGAN: 1 real, 0 fake)
======================================  =====================  ==============================================

C = n + 4, or n + 5 with ``ModelConfig.root_height`` (the root height z, m, last; :meth:`RetargetNet.feature_layout`).
"""

from __future__ import annotations

import math

import torch
from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn

from xmorph.kinematics.fk import ForwardKinematics
from xmorph.motion.dataset import FeatureStats
from xmorph.motion.features import FeatureLayout
from xmorph.retarget.config import ModelConfig
from xmorph.retarget.morphology import DESCRIPTOR_SIZE, SIDES, SideLayout, side_layout
from xmorph.spec.task import TaskSpec


def sinusoidal_code(index: torch.Tensor, dim: int) -> torch.Tensor:
    """Fixed sinusoidal code [..., dim] of integer positions ``index`` (Transformer-style)."""
    half = dim // 2
    freq = torch.exp(-math.log(10000.0) * torch.arange(half, dtype=torch.float32) / max(half, 1))
    angle = index.float()[..., None] * freq
    code = torch.cat([angle.sin(), angle.cos()], dim=-1)
    return nn.functional.pad(code, (0, dim - code.shape[-1]))


def feature_layout(robot, cfg: ModelConfig) -> FeatureLayout:
    """The feature layout of ``robot`` (a RobotSpec) under ``cfg``: [q | v_local | ω_z], plus the root height
    with ``cfg.root_height``."""
    return FeatureLayout(robot.num_joints, height=cfg.root_height)


def _mlp(inp: int, hidden: int, out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(inp, hidden), nn.GELU(), nn.Linear(hidden, out))


class SkeletonEncoder(nn.Module):
    """S^r: morphology descriptor [..., n, 11] → embedding e^r [..., K, skeleton_dim] (one per shared part;
    a part's joints are mean-pooled, ``root`` pools all joints)."""

    def __init__(self, layout: SideLayout, cfg: ModelConfig):
        super().__init__()
        e = cfg.skeleton_dim
        self.joint_mlp = _mlp(DESCRIPTOR_SIZE, e, e)
        pool = torch.zeros(layout.num_parts, layout.num_joints)
        for p in range(layout.num_parts - 1):
            pool[p, layout.joints_in(p)] = 1.0
        pool[-1] = 1.0
        self.register_buffer("pool", pool / pool.sum(-1, keepdim=True).clamp(min=1.0))
        self.part_code = nn.Parameter(torch.zeros(layout.num_parts, e))
        self.out = nn.Linear(e, e)

    def forward(self, descriptor: torch.Tensor) -> torch.Tensor:
        h = self.joint_mlp(descriptor)
        return self.out(torch.einsum("kn,...ne->...ke", self.pool, h) + self.part_code)


class MaskedAttentionLayer(nn.Module):
    """A post-norm transformer encoder layer (as ``nn.TransformerEncoderLayer``) with an additive mask that can
    compute only some query rows: tokens [N, S, d], mask [S, S] → [N, S, d], or [N, len(rows), d] for ``rows``."""

    def __init__(self, d: int, heads: int, ff: int, dropout: float):
        super().__init__()
        self.attn = nn.MultiheadAttention(d, heads, dropout=dropout, batch_first=True)
        self.ff = nn.Sequential(nn.Linear(d, ff), nn.GELU(), nn.Dropout(dropout), nn.Linear(ff, d))
        self.norm1, self.norm2 = nn.LayerNorm(d), nn.LayerNorm(d)
        self.drop = nn.Dropout(dropout)

    def forward(self, tokens: torch.Tensor, mask: torch.Tensor, rows: torch.Tensor | None = None) -> torch.Tensor:
        query = tokens if rows is None else tokens[:, rows]
        mask = mask if rows is None else mask[rows]
        h, _ = self.attn(query, tokens, tokens, attn_mask=mask, need_weights=False)
        x = self.norm1(query + self.drop(h))
        return self.norm2(x + self.drop(self.ff(x)))


class MotionEncoder(nn.Module):
    """E^r: normalised features [B, T, C] → latent [B, T', K, latent_dim].

    Per frame: PAN's scalar embedding of each joint (MLP(q_j)·√d + sinusoidal code of the joint's slot in
    its part), learned part tokens in front, and root tokens MLP(v) (MLP(v, z) with a height channel),
    MLP(ω_z); one masked transformer
    (mask from the task's correspondences); the part and root outputs then go through body-part-masked
    (grouped) temporal convolutions, kernel ``kernel_size``, stride 2.
    """

    def __init__(self, layout: SideLayout, cfg: ModelConfig):
        super().__init__()
        d, self.n, self.P, self.K = cfg.token_dim, layout.num_joints, len(layout.parts), layout.num_parts
        self.d = d
        self.joint_mlp = _mlp(1, d, d)
        self.register_buffer("joint_code", sinusoidal_code(torch.tensor(layout.joint_slot), d))
        self.part_tokens = nn.Parameter(torch.randn(self.P, d) * 0.02)
        self.vel_mlp = _mlp(3 + int(cfg.root_height), d, d)
        self.height_channel = feature_layout(layout.robot, cfg).height_channel   # slice, or None without it
        self.yaw_mlp = _mlp(1, d, d)
        self.register_buffer("mask", layout.attention_mask)
        self.layers = nn.ModuleList(MaskedAttentionLayer(d, cfg.num_heads, cfg.ff_dim, cfg.dropout)
                                    for _ in range(cfg.num_layers))
        # only part and root tokens leave the encoder: the last layer computes just those rows
        self.register_buffer("out_rows", torch.tensor([*range(self.P), layout.num_tokens - 2, layout.num_tokens - 1]))
        self.root_proj = nn.Linear(2 * d, d)
        convs, c_in = [], d
        for _ in range(cfg.conv_layers):
            convs += [nn.Conv1d(self.K * c_in, self.K * cfg.latent_dim, cfg.kernel_size, stride=2,
                                padding=cfg.kernel_size // 2, groups=self.K, padding_mode="reflect"),
                      nn.LeakyReLU(0.2)]
            c_in = cfg.latent_dim
        self.convs = nn.Sequential(*convs[:-1])  # no activation on the latent itself
        self.latent_dim = cfg.latent_dim

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        B, T, _ = features.shape
        x = features.reshape(B * T, -1)
        q = x[:, : self.n, None]
        joints = self.joint_mlp(q) * math.sqrt(self.d) + self.joint_code
        vel = x[:, self.n: self.n + 3]
        if self.height_channel is not None:
            vel = torch.cat([vel, x[:, self.height_channel]], dim=-1)
        root = torch.stack([self.vel_mlp(vel), self.yaw_mlp(x[:, self.n + 3: self.n + 4])], 1)
        tokens = torch.cat([self.part_tokens.expand(B * T, -1, -1), joints, root], dim=1)
        for i, layer in enumerate(self.layers):
            rows = self.out_rows if i == len(self.layers) - 1 else None
            tokens = layer(tokens, self.mask, rows)
        out = tokens  # [B*T, P + 2, d]
        parts = torch.cat([out[:, : self.P], self.root_proj(out[:, -2:].reshape(B * T, 1, 2 * self.d))], dim=1)
        h = parts.reshape(B, T, self.K * self.d).transpose(1, 2)
        z = self.convs(h)  # [B, K*latent, T']
        return z.reshape(B, self.K, self.latent_dim, -1).permute(0, 3, 1, 2)


class MaskedLinear(nn.Linear):
    """A linear layer whose weight is multiplied by a fixed 0/1 mask [out, in]."""

    def __init__(self, mask: torch.Tensor):
        super().__init__(mask.shape[1], mask.shape[0])
        self.register_buffer("mask", mask.float())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return nn.functional.linear(x, self.weight * self.mask, self.bias)


class MotionDecoder(nn.Module):
    """D^r: latent [B, T', K, c] and e^r [B, K, e] (or [K, e]) → normalised features [B, T, C].

    e^r is added to each part's latent; ``conv_layers`` temporal deconvolutions (×2 linear upsampling +
    grouped conv, kernel ``kernel_size``) per part; a joint head where each joint reads its own part and
    ``root`` (joints in no part read all parts), and a root-motion head over all parts.
    """

    def __init__(self, layout: SideLayout, cfg: ModelConfig):
        super().__init__()
        self.K, c, self.n = layout.num_parts, cfg.latent_dim, layout.num_joints
        self.c = c
        self.skel = nn.Linear(cfg.skeleton_dim, c)
        deconvs = []
        for _ in range(cfg.conv_layers):
            deconvs += [nn.Upsample(scale_factor=2, mode="linear", align_corners=False),
                        nn.Conv1d(self.K * c, self.K * c, cfg.kernel_size, padding=cfg.kernel_size // 2,
                                  groups=self.K, padding_mode="reflect"),
                        nn.LeakyReLU(0.2)]
        self.deconvs = nn.Sequential(*deconvs)
        mask = torch.zeros(self.n, self.K * c)
        for j, p in enumerate(layout.joint_part):
            if p < 0:
                mask[j] = 1.0
            else:
                mask[j, p * c: (p + 1) * c] = 1.0
                mask[j, (self.K - 1) * c:] = 1.0
        self.joint_head = MaskedLinear(mask)
        self.root_head = _mlp(self.K * c, 2 * c, 4 + int(cfg.root_height))

    def forward(self, latent: torch.Tensor, skeleton_embedding: torch.Tensor) -> torch.Tensor:
        B, Tq = latent.shape[:2]
        e = self.skel(skeleton_embedding)
        if e.dim() == 2:
            e = e.expand(B, -1, -1)
        z = latent + e[:, None]
        h = self.deconvs(z.permute(0, 2, 3, 1).reshape(B, self.K * self.c, Tq)).transpose(1, 2)
        return torch.cat([self.joint_head(h), self.root_head(h)], dim=-1)


class Discriminator(nn.Module):
    """Disc^r (LSGAN): FK body positions [B, T, nb, 3] (root frame, m) and root motion [B, T, 4]
    → per-window-frame scores [B, T'] (temporal convs, kernel ``dis_kernel_size``, stride 2)."""

    def __init__(self, num_bodies: int, cfg: ModelConfig):
        super().__init__()
        layers, c_in = [], num_bodies * 3 + 4
        for _ in range(cfg.dis_layers - 1):
            layers += [nn.Conv1d(c_in, cfg.dis_hidden, cfg.dis_kernel_size, stride=2, padding=cfg.dis_kernel_size // 2),
                       nn.LeakyReLU(0.2)]
            c_in = cfg.dis_hidden
        layers.append(nn.Conv1d(c_in, 1, cfg.dis_kernel_size, padding=cfg.dis_kernel_size // 2))
        self.net = nn.Sequential(*layers)

    def forward(self, body_pos: torch.Tensor, root_motion: torch.Tensor) -> torch.Tensor:
        x = torch.cat([body_pos.flatten(-2), root_motion], dim=-1).transpose(1, 2)
        return self.net(x).squeeze(1)


class RetargetNet(nn.Module):
    """All modules of one task: ``encoders``/``decoders``/``skeletons``/``discriminators`` keyed by side,
    the per-side FK (body positions and the task's contact/EE points) and normalisation stats (buffers)."""

    def __init__(self, task: TaskSpec, cfg: ModelConfig | None = None):
        super().__init__()
        self.task, self.cfg = task, cfg or ModelConfig()
        self.layouts = {s: side_layout(task, s) for s in SIDES}
        self.encoders = nn.ModuleDict({s: MotionEncoder(self.layouts[s], self.cfg) for s in SIDES})
        self.decoders = nn.ModuleDict({s: MotionDecoder(self.layouts[s], self.cfg) for s in SIDES})
        self.skeletons = nn.ModuleDict({s: SkeletonEncoder(self.layouts[s], self.cfg) for s in SIDES})
        self.fk = nn.ModuleDict()
        self.body_names, self.contacts, self.ees = {}, {}, {}
        for s in SIDES:
            robot = self.layouts[s].robot
            model = robot.robot_model
            bodies = [model.body(b).name for b in range(1, model.nbody)]
            contacts = task.source_contacts if s == "source" else task.target_contacts
            ees = [p.source if s == "source" else p.target for p in task.end_effectors]
            extra = [p for p in dict.fromkeys(contacts + ees) if p not in bodies]
            self.fk[s] = ForwardKinematics(robot, bodies + extra)
            self.body_names[s], self.contacts[s], self.ees[s] = bodies, list(contacts), ees
            self.register_buffer(f"descriptor_{s}", self.layouts[s].descriptor())
            size = self.feature_layout(s).size
            self.register_buffer(f"mean_{s}", torch.zeros(size))
            self.register_buffer(f"std_{s}", torch.ones(size))
        self.discriminators = nn.ModuleDict({s: Discriminator(len(self.body_names[s]), self.cfg) for s in SIDES})

    # ---------------------------------------------------------------- helpers
    @property
    def time_multiple(self) -> int:
        return 2 ** self.cfg.conv_layers

    def robot(self, side: str):
        return self.layouts[side].robot

    def feature_layout(self, side: str) -> FeatureLayout:
        """The feature layout of ``side`` (:func:`feature_layout`)."""
        return feature_layout(self.robot(side), self.cfg)

    def descriptor(self, side: str) -> torch.Tensor:
        return getattr(self, f"descriptor_{side}")

    def set_stats(self, side: str, stats: FeatureStats) -> None:
        getattr(self, f"mean_{side}").copy_(stats.mean.float())
        getattr(self, f"std_{side}").copy_(stats.std.float())

    def normalize(self, side: str, x: torch.Tensor) -> torch.Tensor:
        return (x - getattr(self, f"mean_{side}")) / getattr(self, f"std_{side}")

    def denormalize(self, side: str, x: torch.Tensor) -> torch.Tensor:
        return x * getattr(self, f"std_{side}") + getattr(self, f"mean_{side}")

    def embedding(self, side: str) -> torch.Tensor:
        """e^side [K, skeleton_dim]."""
        return self.skeletons[side](self.descriptor(side))

    def encode(self, side: str, features: torch.Tensor) -> torch.Tensor:
        return self.encoders[side](features)

    def decode(self, side: str, latent: torch.Tensor) -> torch.Tensor:
        return self.decoders[side](latent, self.embedding(side))

    def retarget(self, features: torch.Tensor, src: str = "source", dst: str = "target") -> torch.Tensor:
        """Normalised ``src`` features [B, T, C_src] → normalised ``dst`` features [B, T, C_dst]."""
        return self.decode(dst, self.encode(src, features))

    def local_fk(self, side: str, joint_pos: torch.Tensor) -> torch.Tensor:
        """Positions [..., F, 3] (m) of all FK frames with the root at the origin, identity orientation."""
        root_pos = joint_pos.new_zeros(*joint_pos.shape[:-1], 3)
        root_quat = torch.zeros_like(root_pos[..., :1]).expand(*root_pos.shape[:-1], 4).clone()
        root_quat[..., 0] = 1.0
        return self.fk[side](joint_pos, root_pos, root_quat).pos

    def disc_inputs(self, side: str, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(body_pos [B, T, nb, 3], root_motion [B, T, 4]) of normalised features, for Disc^side."""
        raw = self.denormalize(side, features)
        n = self.robot(side).num_joints
        pos = self.local_fk(side, raw[..., :n])[..., : len(self.body_names[side]), :]
        return pos, raw[..., n: n + 4]


# -------------------------------------------------------------------- TensorDict modules
def skeleton_module(net: RetargetNet, side: str) -> TensorDictModule:
    """S^side: ``(side, "skeleton")`` [B, n, 11] → ``(side, "skeleton_embedding")`` [B, K, e]."""
    return TensorDictModule(net.skeletons[side], in_keys=[(side, "skeleton")], out_keys=[(side, "skeleton_embedding")])


def encoder_module(net: RetargetNet, side: str) -> TensorDictModule:
    """E^side: ``(side, "features")`` [B, T, C] → ``(side, "latent")`` [B, T', K, c]."""
    return TensorDictModule(net.encoders[side], in_keys=[(side, "features")], out_keys=[(side, "latent")])


def decoder_module(net: RetargetNet, side: str, latent_key=None, out_key=None) -> TensorDictModule:
    """D^side: ``latent_key`` (default ``(side, "latent")``) and ``(side, "skeleton_embedding")``
    → ``out_key`` (default ``(side, "decoded")``) [B, T, C]."""
    return TensorDictModule(net.decoders[side], in_keys=[latent_key or (side, "latent"), (side, "skeleton_embedding")],
                            out_keys=[out_key or (side, "decoded")])


def discriminator_module(net: RetargetNet, side: str) -> TensorDictModule:
    """Disc^side: ``(side, "body_pos")`` [B, T, nb, 3], ``(side, "root_motion")`` [B, T, 4] → ``(side, "score")``."""
    return TensorDictModule(net.discriminators[side], in_keys=[(side, "body_pos"), (side, "root_motion")],
                            out_keys=[(side, "score")])


def retarget_module(net: RetargetNet, src: str = "source", dst: str = "target") -> TensorDictSequential:
    """m̂^{src→dst} = D^dst(E^src(m^src), S^dst(M^dst)): reads ``(src, "features")`` and ``(dst, "skeleton")``,
    writes ``(src, "latent")``, ``(dst, "skeleton_embedding")`` and ``("retargeted", "features")``."""
    return TensorDictSequential(encoder_module(net, src), skeleton_module(net, dst),
                                decoder_module(net, dst, (src, "latent"), ("retargeted", "features")))


def skeleton_batch(net: RetargetNet, side: str, batch: int) -> torch.Tensor:
    """The descriptor of ``side`` expanded to [batch, n, 11], for the ``(side, "skeleton")`` key."""
    return net.descriptor(side).expand(batch, -1, -1)
