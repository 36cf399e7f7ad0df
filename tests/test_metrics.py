"""Reference (Table 1) and tracking (Table 2) metrics on clips whose values are known by construction."""

import json
import math

import numpy as np
import pytest

from xmorph.cli import main
from xmorph.metrics import (
    MetricsError,
    ReferenceMetricParams,
    TrackingMetricParams,
    foot_contact_offsets,
    joint_errors,
    reference_metrics,
    reference_metrics_batch,
    tracking_metrics,
)
from xmorph.motion import MotionClip
from xmorph.motion.fk import clip_points
from xmorph.spec import load_robot

FPS = 30.0


@pytest.fixture(scope="module")
def go2():
    return load_robot("go2")


@pytest.fixture(scope="module")
def g1():
    return load_robot("g1")


def stand_pose(spec):
    """Go2: its default stand (four feet level); G1: the zero pose (straight legs, soles level)."""
    return np.zeros(spec.num_joints) if spec.name == "g1" else np.array(spec.default_pose)


def standing_height(spec, pose):
    """Root height at which the lowest foot's contact surface touches z = 0 (level root)."""
    clip = MotionClip.from_arrays(np.tile(pose, (2, 1)), np.zeros((2, 3)), np.tile([1.0, 0, 0, 0], (2, 1)),
                                  robot=spec.name, joint_names=spec.joint_names, fps=FPS)
    sole = clip_points(clip, spec, spec.feet)[0, :, 2].numpy() - foot_contact_offsets(spec)
    return -float(sole.min())


def make_clip(spec, frames=90, lift=0.0, velocity=(0.0, 0.0, 0.0), yaw=0.0, yaw_rate=0.0, joint_pos=None):
    """The robot standing (feet on the floor), raised by ``lift`` m, its root moving at a constant world
    ``velocity`` (m/s) and turning at ``yaw_rate`` (rad/s) from heading ``yaw``."""
    pose = stand_pose(spec)
    t = np.arange(frames) / FPS
    root = np.zeros((frames, 3))
    root[:, 2] = standing_height(spec, pose) + lift
    root += np.outer(t, velocity)
    heading = yaw + yaw_rate * t
    quat = np.stack([np.cos(heading / 2), 0 * t, 0 * t, np.sin(heading / 2)], axis=-1)
    q = np.tile(pose, (frames, 1)) if joint_pos is None else joint_pos
    return MotionClip.from_arrays(q, root, quat, robot=spec.name, joint_names=spec.joint_names, fps=FPS, name="test")


def test_foot_contact_offsets(go2, g1):
    assert foot_contact_offsets(go2) == pytest.approx([0.022] * 4)     # foot-sphere centres
    assert foot_contact_offsets(g1) == pytest.approx([0.0] * 4)        # sole sites
    assert foot_contact_offsets(load_robot("yuna")) == pytest.approx([0.03] * 6)


# ---------------------------------------------------------------------------------------------- reference
def test_standing_still_is_clean(go2):
    m = reference_metrics(make_clip(go2), go2)
    assert m["foot_slip"] == pytest.approx(0.0, abs=1e-9)
    assert m["root_speed_p95"] == pytest.approx(0.0, abs=1e-9)
    assert m["penetration_p95"] == pytest.approx(0.0, abs=1e-9)
    assert m["contact_height_err"] == pytest.approx(0.0, abs=1e-9)
    assert m["floating_err"] == pytest.approx(0.0, abs=1e-9)
    assert m["joint_acc_p95"] == pytest.approx(0.0, abs=1e-9)
    assert m["near_ground_fraction"] == 1.0 and m["contact_fraction"] == 1.0 and m["frames"] == 90
    assert m["airborne_fraction"] == 0.0


@pytest.mark.parametrize("robot", ["go2", "g1"])
def test_sunk_2cm(robot, go2, g1):
    spec = {"go2": go2, "g1": g1}[robot]
    m = reference_metrics(make_clip(spec, lift=-0.02), spec)
    assert m["penetration_p95"] == pytest.approx(2.0, abs=1e-6)
    assert m["contact_height_err"] == pytest.approx(2.0, abs=1e-6)     # all feet in contact, 2 cm below the floor
    assert m["floating_err"] == pytest.approx(0.0, abs=1e-9)
    assert m["foot_slip"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("robot", ["go2", "g1"])
def test_lifted_3cm_floats(robot, go2, g1):
    spec = {"go2": go2, "g1": g1}[robot]
    m = reference_metrics(make_clip(spec, lift=0.03), spec)
    assert m["contact_fraction"] == 1.0                                 # still and below contact_height = 5 cm
    assert m["floating_err"] == pytest.approx(3.0, abs=1e-6)
    assert m["contact_height_err"] == pytest.approx(3.0, abs=1e-6)
    assert m["penetration_p95"] == pytest.approx(0.0, abs=1e-9)
    assert m["near_ground_fraction"] == 0.0 and math.isnan(m["foot_slip"])   # 3 cm > near_ground_height 2.5 cm
    assert m["airborne_fraction"] == 1.0                               # no foot near the ground in any frame
    higher = reference_metrics(make_clip(spec, lift=0.03), spec, ReferenceMetricParams(contact_height=0.02))
    assert higher["contact_fraction"] == 0.0 and math.isnan(higher["floating_err"])


@pytest.mark.parametrize("robot", ["go2", "g1"])
def test_constant_joint_acceleration(robot, go2, g1):
    spec = {"go2": go2, "g1": g1}[robot]
    a = 7.5                                                             # rad/s², ± per joint
    t = np.arange(60) / FPS
    signs = np.where(np.arange(spec.num_joints) % 2 == 0, 1.0, -1.0)
    q = stand_pose(spec) + 0.5 * np.outer(t**2, a * signs)
    m = reference_metrics(make_clip(spec, frames=60, joint_pos=q), spec)
    assert m["joint_acc_p95"] == pytest.approx(a, rel=1e-6)


def test_root_at_constant_speed_slides_the_feet(go2):
    speed = 1.5
    direction = np.array([np.cos(0.7), np.sin(0.7), 0.0])
    m = reference_metrics(make_clip(go2, velocity=speed * direction, yaw=2.0), go2)
    assert m["root_speed_p95"] == pytest.approx(speed, rel=1e-9)
    assert m["foot_slip"] == pytest.approx(100 * speed, rel=1e-6)     # every foot on the floor, dragged along
    assert m["contact_fraction"] == 0.0                                # too fast to be a planted foot


def test_airborne_fraction_counts_frames_with_every_foot_up(go2):
    hops = make_clip(go2, frames=60, lift=np.where(np.arange(60) < 20, 0.0, 0.03))   # down 20 frames, then up 3 cm
    assert reference_metrics(hops, go2)["airborne_fraction"] == pytest.approx(40 / 60)
    clips = [make_clip(go2, frames=30), make_clip(go2, frames=90, lift=0.03)]
    assert reference_metrics_batch(clips, go2)["airborne_fraction"] == pytest.approx(0.75)   # frame-weighted



def test_unbalanced_fraction_counts_still_frames_off_their_feet(go2):
    """Standing on four feet: every frame still and balanced. Both front paws lifted 7 cm (two feet down, CoM
    between the front and rear legs): unbalanced. Moving at 0.5 m/s or turning at 1 rad/s: no still frame."""
    assert reference_metrics(make_clip(go2), go2)["still_fraction"] == 1.0
    assert reference_metrics(make_clip(go2), go2)["unbalanced_fraction"] == 0.0
    q = np.tile(stand_pose(go2), (90, 1))
    for joint in ("FR_thigh_joint", "FR_calf_joint", "FL_thigh_joint", "FL_calf_joint"):
        q[:, go2.joint_names.index(joint)] -= 0.3
    assert reference_metrics(make_clip(go2, joint_pos=q), go2)["unbalanced_fraction"] == 1.0
    for moving in (make_clip(go2, velocity=(0.5, 0.0, 0.0)), make_clip(go2, yaw_rate=1.0)):
        m = reference_metrics(moving, go2)
        assert m["still_fraction"] == 0.0 and math.isnan(m["unbalanced_fraction"])

def test_batch_is_frame_weighted(go2):
    still, moving = make_clip(go2, frames=50), make_clip(go2, frames=150, velocity=(1.5, 0, 0))
    m = reference_metrics_batch([still, moving], go2)
    assert m["frames"] == 200
    assert m["foot_slip"] == pytest.approx((50 * 0.0 + 150 * 150.0) / 200, rel=1e-6)
    assert m["root_speed_p95"] == pytest.approx(1.5)
    assert reference_metrics_batch([still, moving])["foot_slip"] == pytest.approx(m["foot_slip"])  # clip.robot


def test_bad_parameters_and_robot(go2, g1):
    with pytest.raises(MetricsError):
        ReferenceMetricParams(contact_speed=-1.0)
    with pytest.raises(MetricsError):
        ReferenceMetricParams(near_ground_height=float("nan"))
    with pytest.raises(Exception, match="joints do not match"):
        reference_metrics(make_clip(go2), g1)


# ---------------------------------------------------------------------------------------------- tracking
def test_tracking_identical_is_zero(go2):
    ref = make_clip(go2, velocity=(0.5, 0.2, 0.0), yaw_rate=0.3)
    m = tracking_metrics(ref, ref, go2)
    for key in ("joint_mae", "root_vel_rmse", "yaw_rate_rmse", "base_height_std", "base_height_err_mean"):
        assert m[key] == pytest.approx(0.0, abs=1e-9), key
    still = make_clip(go2)
    assert tracking_metrics(still, still, go2)["foot_slip"] == pytest.approx(0.0, abs=1e-9)


def test_tracking_joint_offset_2deg(g1):
    ref = make_clip(g1)
    q = ref.joint_pos.numpy() + np.where(np.arange(g1.num_joints) % 3 == 0, 1.0, -1.0) * math.radians(2.0)
    m = tracking_metrics(ref, make_clip(g1, joint_pos=q), g1)
    assert m["joint_mae"] == pytest.approx(2.0, rel=1e-9)
    assert m["root_vel_rmse"] == pytest.approx(0.0, abs=1e-9)


def test_joint_errors_pool_frames_and_keep_the_sign(g1):
    ref = make_clip(g1)
    q = ref.joint_pos.numpy().copy()
    q[:, 0] += math.radians(2.0)                                  # held 2° high
    q[::2, 1] += math.radians(3.0)                                # every other frame 3° high
    q[1::2, 1] -= math.radians(3.0)                               # and 3° low
    exe = MotionClip.from_arrays(q, ref.root_pos, ref.root_quat, robot="g1", joint_names=g1.joint_names, fps=FPS)
    e = joint_errors([(ref, exe), (ref, ref)], g1)                 # pooled with a perfect clip: half the frames
    first, second = g1.joint_names[0], g1.joint_names[1]
    assert (e[first]["mae"], e[first]["bias"]) == (pytest.approx(1.0), pytest.approx(1.0))
    assert (e[second]["mae"], e[second]["bias"]) == (pytest.approx(1.5), pytest.approx(0.0, abs=1e-9))
    assert e[g1.joint_names[2]]["mae"] == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(MetricsError, match="no clip"):
        joint_errors([], g1)


def test_tracking_base_height(go2):
    ref = make_clip(go2)
    offset = tracking_metrics(ref, make_clip(go2, lift=0.01), go2)
    assert offset["base_height_std"] == pytest.approx(0.0, abs=1e-9)   # std of the error: a constant offset is 0
    assert offset["base_height_err_mean"] == pytest.approx(1.0, rel=1e-6)
    root = ref.root_pos.numpy().copy()
    root[:, 2] += 0.01 * np.sin(2 * np.pi * np.arange(90) / FPS)        # 3 whole periods of ±1 cm
    bobbing = MotionClip.from_arrays(ref.joint_pos, root, ref.root_quat, robot="go2", joint_names=go2.joint_names, fps=FPS)
    m = tracking_metrics(ref, bobbing, go2)
    assert m["base_height_std"] == pytest.approx(1.0 / math.sqrt(2), rel=1e-6)


def test_tracking_near_ground_share(go2):
    standing, hovering = make_clip(go2), make_clip(go2, lift=0.05)        # feet on the floor / 5 cm up
    m = tracking_metrics(hovering, standing, go2)
    assert m["near_ground_share"] == pytest.approx(1.0) and m["ref_near_ground_share"] == pytest.approx(0.0)
    assert tracking_metrics(standing, hovering, go2)["near_ground_share"] == pytest.approx(0.0)



def test_tracking_soft_contact_foot_slip(go2):
    """The authors' weighting: exp(−(h/σ)²), h the foot point's height (2.2 cm for a planted Go2 foot)."""
    moving = make_clip(go2, velocity=(0.5, 0.0, 0.0))                      # feet on the floor, sliding at 0.5 m/s
    m = tracking_metrics(moving, moving, go2)
    assert m["foot_slip_soft"] == pytest.approx(50.0, rel=1e-6) and m["foot_slip"] == pytest.approx(50.0, rel=1e-6)
    assert m["touching_share"] == 1.0 and m["foot_slip_touching"] == pytest.approx(50.0, rel=1e-6)
    still = make_clip(go2)
    root = still.root_pos.numpy().copy()                                    # second half: 2 cm up, moving 0.5 m/s
    half = np.arange(90) >= 45
    root[:, 2] += 0.02 * half
    root[:, 0] += 0.5 * np.where(half, np.arange(90) - 45, 0) / FPS
    skim = MotionClip.from_arrays(still.joint_pos, root, still.root_quat, robot="go2", joint_names=go2.joint_names,
                                  fps=FPS)
    m = tracking_metrics(skim, skim, go2)
    assert m["near_ground_share"] == pytest.approx(1.0), "the hard 2.5 cm gate counts the skimming feet fully"
    w_low, w_high = math.exp(-(0.022 / 0.025) ** 2), math.exp(-(0.042 / 0.025) ** 2)
    assert m["foot_slip_soft"] == pytest.approx(50 * w_high / (w_low + w_high), rel=0.1)
    assert m["foot_slip_soft"] < m["foot_slip"] / 3, "the soft weight discounts feet a little off the floor"
    assert m["touching_share"] == pytest.approx(0.5, abs=0.02), "only the still first half touches"
    assert m["foot_slip_touching"] < 1.0
    from xmorph.metrics.params import MetricsError, TrackingMetricParams

    with pytest.raises(MetricsError, match="soft_contact_sigma"):
        TrackingMetricParams(soft_contact_sigma=0.0)
    with pytest.raises(MetricsError, match="touch_height"):
        TrackingMetricParams(touch_height=0.05)


def test_tracking_root_velocity_in_heading_frame(go2):
    # Both walk forward at 1 m/s along their own heading: the same local velocity whatever the headings.
    ref = make_clip(go2, velocity=(1.0, 0, 0), yaw=0.0)
    exe = make_clip(go2, velocity=(0, 1.0, 0), yaw=math.pi / 2)
    assert tracking_metrics(ref, exe, go2)["root_vel_rmse"] == pytest.approx(0.0, abs=1e-9)
    faster = make_clip(go2, velocity=(0, 1.3, 0), yaw=math.pi / 2)
    assert tracking_metrics(ref, faster, go2)["root_vel_rmse"] == pytest.approx(0.3, rel=1e-6)
    lagging = tracking_metrics(ref, make_clip(go2, velocity=(0.3, -0.4, 0.5)), go2)    # 0.5 m/s horizontal
    assert (lagging["root_speed"], lagging["ref_root_speed"]) == (pytest.approx(0.5, rel=1e-6), pytest.approx(1.0, rel=1e-6))
    climbing = make_clip(go2, velocity=(1.0, 0, 0.2))
    assert tracking_metrics(ref, climbing, go2)["root_vel_rmse"] == pytest.approx(0.0, abs=1e-9)
    with_z = TrackingMetricParams(include_vertical_velocity=True)
    assert tracking_metrics(ref, climbing, go2, with_z)["root_vel_rmse"] == pytest.approx(0.2, rel=1e-6)


def test_tracking_yaw_rate_across_the_wrap(go2):
    ref = make_clip(go2, frames=150, yaw=3.0)
    exe = make_clip(go2, frames=150, yaw=3.0, yaw_rate=2.0)          # 10 rad: crosses ±π several times
    assert tracking_metrics(ref, exe, go2)["yaw_rate_rmse"] == pytest.approx(2.0, rel=1e-6)


def test_tracking_window_and_mismatch(go2):
    ref = make_clip(go2)
    q = ref.joint_pos.numpy().copy()
    q[:30] += 0.1                                                      # wrong only during the first second
    exe = make_clip(go2, joint_pos=q)
    assert tracking_metrics(ref, exe, go2)["joint_mae"] > 0
    late = tracking_metrics(ref, exe, go2, TrackingMetricParams(skip_start_s=1.0))
    assert late["joint_mae"] == pytest.approx(0.0, abs=1e-12) and late["frames"] == 60
    with pytest.raises(MetricsError, match="frames"):
        tracking_metrics(ref, make_clip(go2, frames=80), go2)
    with pytest.raises(MetricsError, match="leave no frame"):
        tracking_metrics(ref, ref, go2, TrackingMetricParams(skip_start_s=2.0, skip_end_s=1.0))


# ---------------------------------------------------------------------------------------------- CLI
def test_cli_reference_json(go2, tmp_path, capsys):
    still = make_clip(go2, frames=50).save(tmp_path / "still.npz")
    lifted = make_clip(go2, frames=50, lift=0.03).save(tmp_path / "lifted.npz")
    assert main(["metrics", "reference", str(still), str(lifted), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [c["file"] for c in out["clips"]] == [str(still), str(lifted)]
    assert out["clips"][1]["floating_err"] == pytest.approx(3.0, abs=1e-6)
    assert out["clips"][1]["foot_slip"] is None                          # no foot near the ground: NaN → null
    assert out["aggregate"]["frames"] == 100
    assert out["aggregate"]["floating_err"] == pytest.approx(1.5, abs=1e-6)
    assert out["foot_offsets_m"]["go2"]["FL_foot"] == pytest.approx(0.022)
    assert out["units"]["foot_slip"] == "cm/s" and out["params"]["contact_height"] == 0.05
    assert main(["metrics", "reference", str(lifted), "--contact-height", "0.02", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["params"]["contact_height"] == 0.02 and out["clips"][0]["floating_err"] is None
    assert main(["metrics", "reference", str(still), str(lifted)]) == 0   # the human table
    assert "reference quality" in capsys.readouterr().out


def test_cli_tracking_json(go2, tmp_path, capsys):
    ref = make_clip(go2)
    exe = make_clip(go2, joint_pos=ref.joint_pos.numpy() + math.radians(2.0))
    ref_path, exe_path = ref.save(tmp_path / "ref.npz"), exe.save(tmp_path / "exe.npz")
    assert main(["metrics", "tracking", "--reference", str(ref_path), "--executed", str(exe_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["joint_mae"] == pytest.approx(2.0, rel=1e-9) and out["robot"] == "go2"
    assert out["base_height_std"] == pytest.approx(0.0, abs=1e-9) and out["units"]["joint_mae"] == "deg"
    assert main(["metrics", "tracking", "--reference", str(ref_path), "--executed", str(exe_path),
                 "--skip-start-s", "0.5", "--include-vertical-velocity"]) == 0
    assert "tracking quality" in capsys.readouterr().out
    short = make_clip(go2, frames=40).save(tmp_path / "short.npz")
    assert main(["metrics", "tracking", "--reference", str(ref_path), "--executed", str(short)]) == 1
