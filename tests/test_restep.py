"""Re-stepping (xmorph.correct.restep): a gliding walk gets planted feet under the same root; a held limb and a
clean synthesized clip are left as they were; the recipe section is checked."""

import numpy as np
import pytest
import torch

from xmorph.correct.restep import RestepConfig, restep_clip
from xmorph.errors import SpecError, XMorphError
from xmorph.metrics.reference import reference_metrics
from xmorph.motion.clip import MotionClip
from xmorph.spec import load_robot


@pytest.fixture(scope="module")
def yuna():
    return load_robot("yuna")


def gliding_walk(spec, speed=0.3, still=0.5, seconds=3.0, fps=30.0):
    """Legs frozen at the default pose while the root walks forward: every foot slides with the body."""
    t = torch.arange(int((still + seconds) * fps), dtype=torch.float64) / fps
    x = speed * (t - still).clamp(min=0.0)
    q = torch.as_tensor(spec.default_pose, dtype=torch.float64).expand(len(t), -1)
    pos = torch.stack([x, torch.zeros_like(x), torch.full_like(x, spec.nominal_base_height)], -1)
    quat = torch.tensor([1.0, 0.0, 0.0, 0.0], dtype=torch.float64).expand(len(t), 4)
    return MotionClip.from_arrays(q, pos, quat, robot=spec.name, joint_names=spec.joint_names, fps=fps, name="glide")


def test_a_gliding_walk_gets_planted_feet_under_the_same_root(yuna):
    clip = gliding_walk(yuna)
    out = restep_clip(clip, yuna)
    assert torch.equal(out.root_pos, clip.root_pos) and torch.equal(out.root_quat, clip.root_quat)
    before, after = reference_metrics(clip, yuna), reference_metrics(out, yuna)
    assert before["foot_slip"] > 20.0 and after["foot_slip"] < 0.2 * before["foot_slip"]
    assert after["contact_fraction"] > before["contact_fraction"] + 0.3
    assert after["airborne_fraction"] == 0.0
    limits = torch.as_tensor(yuna.joint_limits, dtype=out.joint_pos.dtype)
    assert ((out.joint_pos >= limits[:, 0] - 1e-9) & (out.joint_pos <= limits[:, 1] + 1e-9)).all()
    info = out.meta["restep"]
    assert info["gait"] == "tripod" and 0.75 < info["moving_fraction"] < 0.95 and info["held_fraction"] == 0.0
    assert info["ik_p95_miss_mm"] < 1.0
    assert torch.allclose(out.joint_pos[:10], clip.joint_pos[:10], atol=1e-3)   # standing still: unchanged


def test_a_held_limb_keeps_the_references_joints(yuna):
    from xmorph.motion.synth import synthesize

    clip = synthesize(yuna, "raise_limb", seconds=4.0).clip
    out = restep_clip(clip, yuna)
    assert 0.03 < out.meta["restep"]["held_fraction"] < 1 / 6   # one leg of six, for part of the clip
    assert (out.joint_pos - clip.joint_pos).abs().max() < 0.05   # a clean standing clip is (nearly) a fixed point


def test_another_gait_and_the_section_is_checked(yuna):
    from xmorph.motion.synth import synthesize

    out = restep_clip(gliding_walk(yuna), yuna, RestepConfig(gait="wave"))
    assert out.meta["restep"]["gait"] == "wave"
    assert RestepConfig.from_mapping({"enabled": True, "gait": "ripple"}).gait == "ripple"
    with pytest.raises(XMorphError, match=r"restep\.gait: gait 'tripod' needs 3 rows.*trot"):
        restep_clip(synthesize(load_robot("go2"), "trot", seconds=4.0).clip, load_robot("go2"), RestepConfig(gait="tripod"))
    with pytest.raises(SpecError, match=r"restep\.gait.*tripod"):
        RestepConfig.from_mapping({"gait": "tripd"}, "r.yaml")
    with pytest.raises(SpecError, match=r"restep\.min_period"):
        RestepConfig.from_mapping({"min_period": 0.0}, "r.yaml")
    with pytest.raises(SpecError, match=r"restep\.hold_time"):
        RestepConfig.from_mapping({"hold_time": -1.0}, "r.yaml")
    with pytest.raises(SpecError, match=r"restep\.enable"):
        RestepConfig.from_mapping({"enable": True}, "r.yaml")


def test_the_correct_stage_records_its_settings_for_later_corrections(tmp_path):
    """xmorph skill corrects new clips with a run's corrector; stage.json's record makes them re-step as the
    run's own references did, and a run without the record says how to get one."""
    import json
    from dataclasses import asdict

    from xmorph.pipeline.stages import recorded_restep

    with pytest.raises(XMorphError, match="correct stage has not finished"):
        recorded_restep(tmp_path)
    (tmp_path / "stage.json").write_text('{"stage": "correct", "figu')            # cut short
    with pytest.raises(XMorphError, match="stage.json: not valid JSON"):
        recorded_restep(tmp_path)
    (tmp_path / "stage.json").write_text(json.dumps({"stage": "correct", "figures": {"clips": 3}}))
    with pytest.raises(XMorphError, match="--from correct"):
        recorded_restep(tmp_path)
    cfg = RestepConfig(enabled=True, gait="wave", hold_time=0.8)
    (tmp_path / "stage.json").write_text(json.dumps({"figures": {"clips": 3, "restep": asdict(cfg)}}))
    assert recorded_restep(tmp_path) == cfg


# ------------------------------------------------------------------------------------ causal re-stepping (streams)
def stream(clip, restepper, frames=None):
    """``clip`` fed to ``restepper`` frame by frame (the runtime's Frame type): the re-stepped clip."""
    from xmorph.interfaces.runtime import clip_frames

    q = [restepper.step(f).dof_pos for f in clip_frames(clip)[:frames]]
    n = len(q)
    return MotionClip.from_arrays(torch.tensor(np.asarray(q)), clip.root_pos[:n], clip.root_quat[:n], robot=clip.robot,
                                  joint_names=list(clip.joint_names), fps=clip.fps, name=clip.name)


def test_a_streamed_gliding_walk_gets_planted_feet_frame_by_frame(yuna):
    from xmorph.causal.restep import StreamRestepper

    clip = gliding_walk(yuna)
    restepper = StreamRestepper(yuna, clip.fps)
    out = stream(clip, restepper)
    before, after = reference_metrics(clip, yuna), reference_metrics(out, yuna)
    assert before["foot_slip"] > 20.0 and after["foot_slip"] < 0.2 * before["foot_slip"]
    assert after["contact_fraction"] > before["contact_fraction"] + 0.3
    assert after["airborne_fraction"] == 0.0 and after["penetration_p95"] < 0.5
    assert max(restepper.ik_miss_mm) < 5.0                                     # every foot reached its target
    assert torch.allclose(out.joint_pos[:10], clip.joint_pos[:10], atol=1e-3)   # standing still: unchanged


def test_the_streaming_restepper_is_causal_and_restarts_on_a_time_jump(yuna):
    """A frame's output depends on the frames before it only; a stream that jumps back in time starts over."""
    from xmorph.causal.restep import StreamRestepper
    from xmorph.interfaces.runtime import clip_frames

    clip = gliding_walk(yuna)
    other = gliding_walk(yuna, speed=0.6)                        # the same for the first 0.5 s, then faster
    same = int(0.5 * clip.fps) + 1
    assert torch.equal(clip.root_pos[:same], other.root_pos[:same])
    cut = same + 30
    a = stream(clip, StreamRestepper(yuna, clip.fps), frames=cut)
    b = stream(other, StreamRestepper(yuna, clip.fps), frames=cut)
    assert torch.equal(a.joint_pos[:same], b.joint_pos[:same]) and not torch.equal(a.joint_pos, b.joint_pos)
    restepper = StreamRestepper(yuna, clip.fps)
    frames = clip_frames(clip)
    first = [restepper.step(f).dof_pos for f in frames[:cut]]
    assert restepper.phase is not None                           # walking
    again = [restepper.step(f).dof_pos for f in frames[:cut]]     # the replay starts again at t = 0
    assert all((x == y).all() for x, y in zip(first, again))

