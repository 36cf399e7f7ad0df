"""Fast batched kinematics of a spec's MuJoCo tree for the synthesizer's IK (float64, torch).

The chain is read from the compiled model (``spec.robot_model``): every actuated joint sits at its body's
origin (the spec checks it), so a body's world pose is ``parent ∘ (body_pos, body_quat) ∘ rot(axis, q − q0)``.
Only the bodies above the requested points are computed. The Jacobian is geometric (exact):
column j of point p is ``a_j × (p − o_j)`` for a hinge and ``a_j`` for a slide when joint j moves p.
``tests/test_synth.py`` checks positions against :class:`xmorph.kinematics.fk.ForwardKinematics`, which
builds the same tree with pytorch-kinematics: this one exists for speed, as the IK calls it up to 40 times over
every frame. ``benchmarks/synth_kinematics.py`` (Yuna, 6000 frames, 6 feet, one thread, a loaded host): 105 ms
for the positions, 120 ms with the Jacobian, against 339 ms for pytorch-kinematics' positions alone (Go2: 56 /
87 / 234 ms); pytorch-kinematics has no batched multi-point Jacobian (one ``SerialChain`` per foot).
"""

from __future__ import annotations

import mujoco
import numpy as np
import torch
from pytorch_kinematics.transforms import quaternion_to_matrix as quat_to_matrix

from xmorph.errors import XMorphError

DTYPE = torch.float64


def _skew(axis: torch.Tensor) -> torch.Tensor:
    k = torch.zeros(3, 3, dtype=axis.dtype)
    k[0, 1], k[0, 2], k[1, 0], k[1, 2], k[2, 0], k[2, 1] = -axis[2], axis[1], axis[2], -axis[0], -axis[1], axis[0]
    return k


_EYE = torch.eye(3, dtype=DTYPE)


def _axis_rotation(k: torch.Tensor, k2: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:
    """Rodrigues with the axis' skew matrix ``k`` and ``k2 = k @ k``: [B] angles → [B, 3, 3]."""
    s, c = torch.sin(angle)[:, None, None], torch.cos(angle)[:, None, None]
    return _EYE + s * k + (1 - c) * k2


class TreeKinematics:
    """World positions and Jacobians of named points (sites or bodies) of ``spec``.

    Args:
        spec: a RobotSpec.
        points: site or body names.
    """

    def __init__(self, spec, points: list[str]):
        model: mujoco.MjModel = spec.robot_model
        self.spec, self.points = spec, list(points)
        self.n = spec.num_joints
        names = {model.body(b).name: b for b in range(model.nbody)}
        sites = {model.site(s).name: s for s in range(model.nsite)}
        point_body, point_off = [], []
        for p in self.points:
            if p in sites:
                sid = sites[p]
                point_body.append(int(model.site_bodyid[sid]))
                point_off.append(model.site_pos[sid].copy())
            elif p in names:
                point_body.append(names[p])
                point_off.append(np.zeros(3))
            else:
                raise XMorphError(f"{spec.name}: {p!r} is no site or body of the model")
        root = names[spec.root_body]
        needed: set[int] = set()
        for b in point_body:
            while b != 0:
                needed.add(b)
                if b == root:
                    break
                b = int(model.body_parentid[b])
        self.order = sorted(needed)  # MuJoCo numbers bodies so that parents come first
        joint_of_body: dict[int, int] = {}
        kinds: dict[int, int] = {}
        qpos0: dict[int, float] = {}
        for i, j in enumerate(spec.joint_names):
            jid = model.joint(j).id
            joint_of_body[int(model.jnt_bodyid[jid])] = i
            kinds[i] = int(model.jnt_type[jid])
            qpos0[i] = float(model.qpos0[model.jnt_qposadr[jid]])
        self.root = root
        self.parent = {b: int(model.body_parentid[b]) for b in self.order}
        self.body_pos = {b: torch.tensor(model.body_pos[b], dtype=DTYPE) for b in self.order}
        self.body_rot = {b: quat_to_matrix(torch.tensor(model.body_quat[b], dtype=DTYPE)) for b in self.order}
        self.joint_of_body = {b: joint_of_body[b] for b in self.order if b in joint_of_body}
        self.slide = {i for i, k in kinds.items() if k == int(mujoco.mjtJoint.mjJNT_SLIDE)}
        self.qpos0 = qpos0
        self.axis = {b: torch.tensor(model.jnt_axis[model.joint(spec.joint_names[i]).id], dtype=DTYPE)
                     for b, i in self.joint_of_body.items()}
        self.skew = {b: _skew(a) for b, a in self.axis.items()}
        self.skew2 = {b: k @ k for b, k in self.skew.items()}
        self.point_body = point_body
        self.point_off = torch.tensor(np.array(point_off), dtype=DTYPE).reshape(-1, 3)
        # mask[p, j]: joint j moves point p
        mask = np.zeros((len(self.points), self.n), dtype=bool)
        for k, b in enumerate(point_body):
            while b in self.parent:
                if b in self.joint_of_body:
                    mask[k, self.joint_of_body[b]] = True
                if b == root:
                    break
                b = self.parent[b]
        self.mask = torch.tensor(mask)
        self._pairs = tuple(torch.tensor(v) for v in np.nonzero(mask))
        self.joint_bodies = sorted(self.joint_of_body, key=lambda b: self.joint_of_body[b])

    def forward(self, q: torch.Tensor, root_pos: torch.Tensor, root_rot: torch.Tensor, jacobian: bool = False):
        """Points [B, P, 3] (and Jacobian [B, P, 3, n] w.r.t. the joints) for q [B, n], root [B, 3], [B, 3, 3]."""
        batch = q.shape[0]
        root_rot, root_pos = root_rot.expand(batch, 3, 3).contiguous(), root_pos.expand(batch, 3).contiguous()
        pos: dict[int, torch.Tensor] = {}
        rot: dict[int, torch.Tensor] = {}
        origin = torch.zeros(batch, self.n, 3, dtype=DTYPE)
        axes = torch.zeros(batch, self.n, 3, dtype=DTYPE)
        for b in self.order:
            if b == self.root:
                r, p = root_rot, root_pos
            else:
                parent = self.parent[b]
                r = rot[parent] @ self.body_rot[b]
                p = pos[parent] + rot[parent] @ self.body_pos[b]
            if b in self.joint_of_body:
                i = self.joint_of_body[b]
                a = self.axis[b]
                if i in self.slide:
                    p = p + (r @ a) * (q[:, i] - self.qpos0[i])[:, None]
                    axes[:, i] = r @ a
                else:
                    axes[:, i] = r @ a
                    r = r @ _axis_rotation(self.skew[b], self.skew2[b], q[:, i] - self.qpos0[i])
                origin[:, i] = p
            pos[b], rot[b] = p, r
        pts = torch.stack([pos[b] + rot[b] @ off for b, off in zip(self.point_body, self.point_off)], dim=1)
        if not jacobian:
            return pts
        pidx, jidx = self._pairs
        lever = pts[:, pidx] - origin[:, jidx]                                    # [B, pairs, 3]
        ax = axes[:, jidx]
        vals = torch.linalg.cross(ax, lever, dim=-1)
        if self.slide:
            slide = torch.tensor([int(j) in self.slide for j in jidx])
            vals = torch.where(slide[None, :, None], ax, vals)
        cols = torch.zeros(batch, len(self.points), self.n, 3, dtype=DTYPE)
        cols[:, pidx, jidx] = vals
        return pts, cols.permute(0, 1, 3, 2)                                      # [B, P, 3, n]
