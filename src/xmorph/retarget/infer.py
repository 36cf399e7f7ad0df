"""Inference: whole G1 clips of any length → target-robot MotionClips (or the reverse direction).

The network is fully convolutional in time, so a clip is processed in one pass: it is padded (edge
replicated) to a multiple of 2**conv_layers frames, retargeted, and cropped. The root trajectory is
integrated from the predicted local velocity and yaw rate, starting at the source clip's start position
and heading with the target's nominal base height. In the paper's feature layout (no height channel) the
root height is the integral of the predicted v_z: over a clip of minutes a small bias of v_z drifts the robot
metres up or down (trained windows are ~1 s long and start at the nominal height). The height is therefore
integrated with a leak towards the nominal base height, dz/dt = v_z − (z − z_nom)/τ, τ = ``height_leak_s``
(default 1 s, the order of the training windows; 0 = plain integration). A retargeter trained with
``model.root_height`` predicts the height itself, which is used as it is (``height_leak_s`` is ignored).
Predicted joints are clamped into the target's joint
limits (the joint-limit loss keeps them inside 85 % of the range; the count of clamped values is kept in
``meta['clamped']``).
"""

from __future__ import annotations

from pathlib import Path

import torch
import torch.nn.functional as F

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.features import clip_to_features, features_to_clip, heading_yaw
from xmorph.retarget.config import config_from_dict
from xmorph.retarget.modules import RetargetNet
from xmorph.spec.task import load_task


def load_checkpoint(path: str | Path, device: str | torch.device = "cpu") -> tuple[RetargetNet, dict]:
    """(net in eval mode, checkpoint metadata) from a run directory (its ``best.pt``, else ``last.pt``) or a file."""
    path = Path(path)
    if path.is_dir():
        path = next((path / n for n in ("best.pt", "last.pt") if (path / n).exists()), path / "best.pt")
    if not path.exists():
        raise XMorphError(f"{path}: no retargeter checkpoint — train one with `xmorph train retarget`")
    ckpt = torch.load(path, map_location=device, weights_only=False)
    cfg = config_from_dict(ckpt["config"])
    net = RetargetNet(load_task(ckpt["task"]), cfg.model)
    net.load_state_dict(ckpt["net"])
    return net.to(device).eval(), ckpt


def _pad(x: torch.Tensor, multiple: int) -> torch.Tensor:
    extra = (-x.shape[1]) % multiple
    return F.pad(x.transpose(1, 2), (0, extra), mode="replicate").transpose(1, 2) if extra else x


@torch.no_grad()
def retarget_clips(model: RetargetNet | str | Path, clips: list[MotionClip], *, src: str = "source",
                   dst: str = "target", batch_size: int = 16, device: str | torch.device | None = None,
                   fps: float | None = None, height_leak_s: float = 1.0) -> list[MotionClip]:
    """Retarget ``clips`` (robot of side ``src``) to side ``dst``; clips are batched by padding to a common length.
    ``height_leak_s``: time constant (s) of the root height's leak towards the nominal base height (module doc)."""
    if isinstance(model, (str, Path)):
        model, meta = load_checkpoint(model, device or "cpu")
        fps = fps or meta["fps"]
    net = model.eval()
    device = device or next(net.parameters()).device
    net.to(device)
    src_robot, dst_robot = net.robot(src), net.robot(dst)
    results: list[MotionClip] = []
    for start in range(0, len(clips), batch_size):
        group = clips[start: start + batch_size]
        feats = []
        for c in group:
            c.check_robot(src_robot, c.name)
            if fps is not None and abs(c.fps - fps) > 1e-6:
                raise XMorphError(f"{c.name}: clip is at {c.fps:g} fps, the retargeter was trained at {fps:g} fps "
                                  f"— resample it first (xmorph motion resample --fps {fps:g})")
            feats.append(net.normalize(src, clip_to_features(c, net.feature_layout(src)).float().to(device)))
        longest = max(f.shape[0] for f in feats)
        x = torch.stack([F.pad(f.T, (0, longest - f.shape[0]), mode="replicate").T for f in feats])
        y = net.denormalize(dst, net.retarget(_pad(x, net.time_multiple), src, dst)).cpu().double()
        limits = torch.as_tensor(dst_robot.joint_limits, dtype=torch.float64)
        for c, f, out in zip(group, feats, y):
            out = out[: f.shape[0]].clone()
            n = dst_robot.num_joints
            q = out[:, :n]
            clamped = int(((q < limits[:, 0]) | (q > limits[:, 1])).sum())
            out[:, :n] = torch.maximum(torch.minimum(q, limits[:, 1]), limits[:, 0])
            start_pos = torch.tensor([float(c.root_pos[0, 0]), float(c.root_pos[0, 1]), dst_robot.nominal_base_height],
                                     dtype=torch.float64)
            clip = features_to_clip(out, robot=dst_robot.name, joint_names=dst_robot.joint_names, fps=c.fps,
                                    layout=net.feature_layout(dst), start_pos=start_pos,
                                    start_yaw=float(heading_yaw(c.root_quat[0].double())), name=c.name)
            if height_leak_s > 0 and not net.cfg.root_height:
                clip = _leaky_height(clip, out[:, n + 2], dst_robot.nominal_base_height, height_leak_s)
            clip.meta.update({"retargeted_from": src_robot.name, "task": net.task.name, "clamped": clamped})
            results.append(clip)
    return results


def _leaky_height(clip: MotionClip, v_z: torch.Tensor, z_nom: float, tau: float) -> MotionClip:
    """``clip`` with its root height re-integrated as z_{t+1} = z_t + (v_z,t − (z_t − z_nom)/τ)/fps, z_0 = z_nom."""
    dt, a = 1.0 / clip.fps, min(1.0 / (clip.fps * tau), 1.0)
    e, dev = 0.0, [0.0]  # deviation from z_nom; a first-order recursion on Python floats (fast enough)
    for v in v_z.double().tolist()[:-1]:
        e = e + v * dt - a * e
        dev.append(e)
    pos = clip.root_pos.double().clone()
    pos[:, 2] = z_nom + torch.tensor(dev, dtype=torch.float64)
    return MotionClip.from_arrays(clip.joint_pos, pos, clip.root_quat, robot=clip.robot, joint_names=clip.joint_names,
                                  fps=clip.fps, name=clip.name)


def retarget_clip(model: RetargetNet | str | Path, clip: MotionClip, **kwargs) -> MotionClip:
    """m̂^{h→r} for one clip: ``model`` is a :class:`RetargetNet` or a checkpoint (run directory or ``.pt``)."""
    return retarget_clips(model, [clip], **kwargs)[0]
