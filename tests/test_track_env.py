"""Tracking env: config validation, specs, partial reset, determinism, terms on hand-made states, prior, DR."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from xmorph.errors import SpecError
from xmorph.track import terms as T
from xmorph.track.config import load_track_config, prior_scale, track_config
from xmorph.track.reference import AdaptiveSampler, ReferenceLibrary, synthetic_clip

RECIPE = "recipes/go2_locomotion.yaml"
REFS = {"source": "synthetic", "clips_per_kind": 1, "held_out": 0.0}
SMALL = {"env": {"num_envs": 4, "threads": 1}, "references": {**REFS, "clip_s": 4.0}}


@pytest.fixture(scope="module")
def cfg():
    return load_track_config(RECIPE, overrides=SMALL)


@pytest.fixture(scope="module")
def env(cfg):
    from xmorph.track.env import TrackingEnv

    return TrackingEnv(cfg, seed=3)


def test_recipes_load():
    for robot in ("go2", "yuna", "b2_z1"):
        c = load_track_config(f"recipes/{robot}_locomotion.yaml")
        assert c.robot == robot and c.rewards and c.observations["policy"]


def test_yuna_residual_recipe_changes_only_the_action_offset():
    default, residual = (load_track_config(f"recipes/{n}.yaml") for n in ("yuna_locomotion", "yuna_locomotion_residual"))
    assert (default.env.action_offset, residual.env.action_offset) == ("default", "reference")
    residual.env.action_offset = "default"
    assert residual.env == default.env and residual.rewards == default.rewards


def test_go2_apex_recipe_drops_the_inherited_near_ground_term():
    default, apex = (load_track_config(f"recipes/{name}.yaml") for name in ("go2_locomotion", "go2_locomotion_apex"))
    assert (default.env.kp, default.env.kd, apex.env.kp, apex.env.kd) == (40.0, 1.0, 20.0, 0.5)
    labels = [t.label for t in apex.rewards]
    assert "near_ground_slip" in [t.label for t in default.rewards] and "near_ground_slip" not in labels
    assert len(labels) == len(default.rewards) - 1


def test_config_errors_name_key_and_valid_options():
    base = {"robot": "go2", "observations": {"policy": {"projected_gravity": None}}}
    with pytest.raises(SpecError, match="track.env.num_env.*num_envs"):
        track_config({**base, "env": {"num_env": 3}}, "r.yaml")
    with pytest.raises(SpecError, match="unknown term 'joint_pos_imitaton'.*joint_pos_imitation"):
        track_config({**base, "rewards": {"joint_pos_imitaton": 1.0}}, "r.yaml")
    with pytest.raises(SpecError, match="unknown parameter.*sigma"):
        track_config({**base, "rewards": {"joint_pos_imitation": {"weight": 1.0, "sgima": 0.2}}}, "r.yaml")
    with pytest.raises(SpecError, match="track.rewards.near_ground_slip.sigma.*> 0"):
        track_config({**base, "rewards": {"near_ground_slip": {"weight": -0.5, "sigma": 0.0}}}, "r.yaml")
    with pytest.raises(SpecError, match="track.rewards.yaw_rate.sigma"):
        track_config({**base, "rewards": {"yaw_rate": {"sigma": "wide"}}}, "r.yaml")
    with pytest.raises(SpecError, match="track.rewards.near_ground_slip.speed_offset.*expected float"):
        track_config({**base, "rewards": {"near_ground_slip": {"weight": -0.5, "speed_offset": "0.1"}}}, "r.yaml")
    with pytest.raises(SpecError, match="track.rewards.yaw_rate.weight.*expected float"):
        track_config({**base, "rewards": {"yaw_rate": {"weight": "high"}}}, "r.yaml")
    with pytest.raises(SpecError, match="track.bogus"):
        track_config({**base, "bogus": 1}, "r.yaml")


def test_specs_and_rollout(env):
    from torchrl.envs.utils import check_env_specs

    check_env_specs(env)
    td = env.rollout(10, break_when_any_done=False)
    assert td.batch_size == torch.Size([4, 10])
    assert torch.isfinite(td["next", "reward"]).all()
    assert env.observation_spec["observation"].shape[-1] == td["observation"].shape[-1]


def test_partial_reset_only_touches_masked_worlds(env):
    env.reset()
    td = env.rand_step(env.reset())
    before = env._qpos.copy()
    t_before = env.t.clone()
    mask = torch.tensor([True, False, False, True]).unsqueeze(-1)
    env.reset(td.set("_reset", mask))
    after = env._qpos
    assert np.array_equal(before[1], after[1]) and np.array_equal(before[2], after[2])
    assert torch.equal(env.t[1:3], t_before[1:3])
    assert env.ep_len[0] == 0 and env.ep_len[3] == 0


def test_determinism_by_seed(cfg):
    from xmorph.track.env import TrackingEnv

    def run(seed):
        e = TrackingEnv(cfg, seed=0)
        e.set_seed(seed)
        td = e.reset()
        g = torch.Generator().manual_seed(0)
        rewards = []
        for _ in range(8):
            td["action"] = torch.rand(4, 12, generator=g) * 2 - 1
            _, td = e.step_and_maybe_reset(td)
            rewards.append(td["observation"].clone())
        return torch.stack(rewards)

    a, b, c = run(7), run(7), run(8)
    assert torch.equal(a, b)
    assert not torch.equal(a, c)


def test_apex_prior_is_evaluated_by_the_servos(env):
    """λ = 1: τ = Kp(q0 + s·a − q) + Kp(q̂ − q) = 2Kp((q0 + s·a + q̂)/2 − q); λ = 0 restores the servos."""
    env.reset()
    env.prior_override = 1.0
    try:
        td = env.reset()
        q_next = env.ref("joint_pos", 1).clone()
        td["action"] = torch.zeros(4, 12)
        env.step(td)
        ctrl = torch.from_numpy(env._ctrl[:, env.act_index]).float()
        assert torch.allclose(ctrl, (env.default_pose + q_next) / 2, atol=1e-5)
        kp = env.servo_kp                                                 # per world (kp_scale randomisation)
        gain, bias = env.servo_params()
        assert np.allclose(gain[:, env.act_index, 0], 2 * kp) and np.allclose(bias[:, env.act_index, 1], -2 * kp)
        env.prior_override = 0.0
        env.step(td)
        assert np.allclose(gain[:, env.act_index, 0], kp) and np.allclose(bias[:, env.act_index, 1], -kp)
    finally:
        env.prior_override = None


def test_reference_action_offset_targets_the_next_reference_frame(cfg):
    """``env.action_offset: reference``: a = 0 commands q̂_{t+1}; s·a adds to it; a bad value names the key."""
    import dataclasses

    from xmorph.track.env import TrackingEnv

    residual = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, action_offset="reference"))
    env = TrackingEnv(residual, seed=3)
    env.prior_override = 0.0
    td = env.reset()
    for a in (torch.zeros(4, 12), torch.full((4, 12), 0.5)):
        q_next = env.ref("joint_pos", 1).clone()
        td["action"] = a
        td = env.step(td)["next"]
        ctrl = torch.from_numpy(env._ctrl[:, env.act_index]).float()
        assert torch.allclose(ctrl, q_next + env.action_scale * a, atol=1e-5)
    base = {"robot": "go2", "observations": {"policy": {"projected_gravity": None}}}
    with pytest.raises(SpecError, match="track.env.action_offset.*'residual'.*default, reference"):
        track_config({**base, "env": {"action_offset": "residual"}}, "r.yaml")


def test_prior_schedules():
    from xmorph.track.config import PriorCfg

    assert prior_scale(PriorCfg(schedule="linear", iterations=100), 0) == 1.0
    assert prior_scale(PriorCfg(schedule="linear", iterations=100), 50) == pytest.approx(0.5)
    assert prior_scale(PriorCfg(schedule="linear", iterations=100), 200) == 0.0
    assert prior_scale(PriorCfg(schedule="exp"), 1000) == pytest.approx(0.99 ** 240, rel=1e-6)   # DecAP: ≈ 0.09
    assert prior_scale(PriorCfg(schedule="cosine", iterations=10, hold=5), 3) == 1.0
    assert prior_scale(PriorCfg(schedule="cosine", iterations=10, hold=5), 15) == pytest.approx(0.0, abs=1e-9)


def _fake_env(n=2, nj=3, k=2):
    z = lambda *s: torch.zeros(*s)
    s = SimpleNamespace(q=z(n, nj), qd=z(n, nj), qd_prev=z(n, nj), root_pos=z(n, 3), gravity_b=torch.tensor([[0, 0, -1.0]] * n),
                        lin_vel_b=z(n, 3), ang_vel_b=z(n, 3), points_h=z(n, k, 3), points_w=z(n, k, 3), points_vel_w=z(n, k, 3),
                        feet_contact=torch.zeros(n, k, dtype=torch.bool), bad_contact=torch.zeros(n, 2, dtype=torch.bool),
                        torque=z(n, nj), action=z(n, nj), action_prev=z(n, nj), action_prev2=z(n, nj))
    ref = {"joint_pos": z(n, nj), "root_pos": z(n, 3), "gravity_b": s.gravity_b.clone(), "lin_vel_b": z(n, 3),
           "ang_vel_b": z(n, 3), "points_h": z(n, k, 3), "points_w": z(n, k, 3), "contact": torch.ones(n, k, dtype=torch.bool)}
    return SimpleNamespace(s=s, ref=lambda key, offset=0: ref[key], refs=ref, num_feet=k, foot_offsets=z(k), control_dt=0.02,
                           joint_ids=lambda sel=None: slice(None), default_pose=z(nj), batch_size=(n,),
                           joint_limits=torch.tensor([[-1.0, 1.0]] * nj))


def test_reward_terms_on_hand_made_states():
    e = _fake_env()
    assert torch.allclose(T.REWARDS["joint_pos_imitation"](e, sigma=0.5), torch.ones(2))
    e.s.q[0] = 0.5                                                     # mean sq err 0.25 → exp(-1)
    assert T.REWARDS["joint_pos_imitation"](e, sigma=0.5)[0] == pytest.approx(math.exp(-1.0))
    e.s.root_pos[1, 2] = 0.1
    e.refs["root_pos"][1, 2] = 0.3
    assert torch.allclose(T.REWARDS["base_height_error"](e), torch.tensor([0.0, 0.04]))
    assert T.TERMINATIONS["base_height"](e, threshold=0.15).tolist() == [False, True]
    e.s.feet_contact[0, 0] = True
    e.s.points_vel_w[0, 0] = torch.tensor([0.3, 0.4, 1.0])
    e.s.points_vel_w[0, 1] = torch.tensor([5.0, 5.0, 0.0])           # not in contact: no slip
    assert T.REWARDS["foot_slip"](e)[0] == pytest.approx(0.25)
    e.s.bad_contact[1] = True
    assert T.REWARDS["undesired_contacts"](e).tolist() == [0.0, 2.0]
    assert T.TERMINATIONS["undesired_contact"](e).tolist() == [False, True]
    assert T.REWARDS["airborne"](e).tolist() == [0.0, 1.0]          # world 1: no foot down, reference has one
    e.s.q[1] = torch.tensor([0.95, 0.0, -1.2])                        # soft limit 0.9: 0.05 + 0.3 beyond
    assert T.REWARDS["joint_limits"](e, soft=0.9)[1] == pytest.approx(0.35, abs=1e-6)
    e.s.gravity_b[0] = torch.tensor([0.0, math.sin(1.0), -math.cos(1.0)])
    assert T.TERMINATIONS["orientation"](e, threshold=0.8).tolist() == [True, False]
    e.s.points_w[0, 0, 2] = 0.05                                      # world 0's foot 0 stays 5 cm under its reference
    e.refs["points_w"][0, 0, 2] = 0.10
    e.s.points_w[1, :, 0] = 0.3                                        # world 1: feet off in x only, heights right
    assert T.REWARDS["foot_height_imitation"](e, sigma=0.1).tolist() == pytest.approx([math.exp(-0.25), 1.0], rel=1e-5)


def test_swing_clearance_costs_only_low_moving_feet():
    e = _fake_env()
    clear = T.REWARDS["swing_clearance"]
    e.s.points_w[:, :, 2] = 0.01                                       # every sole 1 cm up, 4 cm under the target
    assert clear(e, height=0.05).tolist() == [1.0, 1.0]               # still feet cost nothing
    e.s.points_vel_w[0, 0, 0] = 100.0                                  # world 0's foot 0 shuffles (tanh ≈ 1)
    e.s.points_vel_w[1, 0, 0] = 100.0
    e.s.points_w[1, 0, 2] = 0.06                                       # world 1's moving foot clears the target
    assert clear(e, height=0.05, sigma=0.04).tolist() == pytest.approx([math.exp(-1.0), 1.0], rel=1e-5)
    e.foot_offsets = torch.full((e.num_feet,), 0.01)                   # a 1 cm foot radius lowers the sole to 0
    assert clear(e, height=0.05, sigma=0.05)[0] == pytest.approx(math.exp(-1.0), rel=1e-5)


def test_near_ground_slip_counts_low_moving_feet_touching_or_not():
    e = _fake_env()
    slip = T.REWARDS["near_ground_slip"]
    e.s.points_w[:, :, 2] = 0.0                                        # every sole on the floor, still
    assert slip(e).tolist() == [0.0, 0.0]
    e.s.points_vel_w[:, 0] = torch.tensor([0.3, 0.4, 2.0])            # foot 0 glides at 0.5 m/s (vertical ignored)
    e.s.points_w[1, 0, 2] = 0.025                                      # world 1: 2.5 cm up, not touching
    assert slip(e, sigma=0.025).tolist() == pytest.approx([0.5, 0.5 * math.exp(-1.0)], rel=1e-5)
    e.s.points_w[1, 0, 2] = 0.10                                       # lifted clear: almost free
    assert slip(e, sigma=0.025)[1] < 1e-6
    k = e.num_feet                         # with an offset, each still foot on the floor earns it: lifting is not free
    offset = slip(e, sigma=0.025, speed_offset=0.1)
    assert offset.tolist() == pytest.approx([(0.5 - 0.1) - 0.1 * (k - 1), -0.1 * (k - 1)], abs=1e-6)


def test_contact_match_counts_feet_on_the_reference_schedule():
    e = _fake_env(k=4)                                                 # reference: every foot down
    match = T.REWARDS["contact_match"]
    assert match(e).tolist() == [0.0, 0.0]                             # no foot touches
    e.s.feet_contact[0] = True
    e.s.feet_contact[1, 0] = True
    e.refs["contact"][1, 1] = False                                    # world 1: the reference lifts foot 1
    assert match(e).tolist() == pytest.approx([1.0, 0.5])              # feet 0 (down) and 1 (up) match, 2 and 3 not


def test_stance_slip_counts_the_feet_the_reference_plants_touching_or_not():
    e = _fake_env(k=4)                                                 # reference: every foot down
    slip = T.REWARDS["stance_slip"]
    e.s.points_vel_w[:] = 0.0
    e.s.points_vel_w[:, 0] = torch.tensor([0.3, 0.4, 2.0])            # foot 0 moves 0.5 m/s (vertical ignored)
    e.s.points_w[1, 0, 2] = 0.10                                       # world 1: lifted clear, still counted
    assert slip(e).tolist() == pytest.approx([0.5, 0.5])
    e.refs["contact"][1, 0] = False                                    # the reference swings it: free
    assert slip(e).tolist() == pytest.approx([0.5, 0.0])


def test_swing_skim_counts_the_swinging_feet_near_the_floor():
    e = _fake_env(k=4)                                                 # reference: every foot down
    skim = T.REWARDS["swing_skim"]
    e.s.points_vel_w[:] = 0.0
    e.s.points_vel_w[:, 0] = torch.tensor([0.3, 0.4, 2.0])            # foot 0 moves 0.5 m/s (vertical ignored)
    assert skim(e).tolist() == pytest.approx([0.0, 0.0])               # a planted foot is stance_slip's business
    e.refs["contact"][:, 0] = False                                    # the reference swings it
    assert skim(e).tolist() == pytest.approx([0.5, 0.5])               # its sole on the floor: the whole speed
    e.s.points_w[1, 0, 2] += 0.10                                      # world 1 lifts it 10 cm: free
    assert skim(e).tolist() == pytest.approx([0.5, 0.0], abs=1e-6)


def test_adaptive_sampler_follows_failures():
    from xmorph.spec import load_robot

    spec = load_robot("go2")
    lib = ReferenceLibrary([synthetic_clip(spec, "walk", 6.0, 50.0), synthetic_clip(spec, "trot", 6.0, 50.0, seed=1)], spec, 50.0)
    smp = AdaptiveSampler(lib, bin_s=1.0, uniform_ratio=0.1, alpha=0.5)
    g = torch.Generator().manual_seed(0)
    clip, t = smp.sample(500, g)
    assert (t < lib.lengths[clip]).all() and set(clip.tolist()) == {0, 1}
    for _ in range(5):                                                # every episode of clip 1 fails in its bin 3
        yes = torch.ones(8, dtype=torch.bool)
        smp.update(torch.tensor([1] * 8), torch.tensor([170] * 8), yes, yes)
    clip, t = smp.sample(1000, g)
    frac = ((clip == 1) & (t >= 100) & (t < 200)).float().mean()       # bins 2–3 of clip 1
    assert frac > 0.8


def test_domain_randomisation_is_per_world(cfg):
    from xmorph.track.env import TrackingEnv

    over = {**SMALL, "randomisation": {"friction": [0.3, 1.0], "base_mass_offset": [-1.0, 2.0], "kp_scale": [0.8, 1.2],
                                       "com_offset": {"x": [-0.05, 0.05]}, "push_interval_s": [0.02, 0.04],
                                       "push_lin_vel": {"x": [-0.5, 0.5]}, "external_force": [-40, 40]}}
    e = TrackingEnv(load_track_config(RECIPE, overrides=over), seed=1)
    fr = e.batch.expanded("geom_friction")[:, 0, 0]
    mass = e.batch.expanded("body_mass")[:, e.root_body_id]
    assert len(set(np.round(fr, 6))) == 4 and len(set(np.round(mass, 6))) == 4
    assert (fr >= 0.3).all() and (fr <= 1.0).all()
    td = e.rollout(5, break_when_any_done=False)
    assert torch.isfinite(td["next", "reward"]).all()
    assert np.abs(e._xfrc[:, e.root_body_id, :3]).max() > 0


def test_synth_references_split_by_behaviour_and_drive_the_env():
    from xmorph.errors import XMorphError
    from xmorph.spec import load_robot
    from xmorph.track.config import ReferenceCfg
    from xmorph.track.env import TrackingEnv
    from xmorph.track.reference import load_references

    spec = load_robot("go2")
    rc = ReferenceCfg(source="synth", behaviours=["trot", "turn_in_place"], minutes=0.4, clip_s=3.0, held_out=0.25)
    train, held = load_references(rc, spec, 50.0)
    assert len(train) + len(held) == 8 and len(held) == 2
    assert {c.meta["behaviour"] for c in held} == {"trot", "turn_in_place"}        # held out per behaviour
    assert all(c.meta["label"] for c in train + held)
    with pytest.raises(XMorphError, match="unknown behaviour 'trott'"):
        load_references(ReferenceCfg(source="synth", behaviours=["trott"], minutes=0.1), spec, 50.0)
    over = {**SMALL, "references": {"source": "synth", "behaviours": ["trot", "stand"], "minutes": 0.2, "clip_s": 3.0,
                                    "held_out": 0.0}}
    e = TrackingEnv(load_track_config(RECIPE, overrides=over), seed=0)
    td = e.rollout(5, break_when_any_done=False)
    assert torch.isfinite(td["next", "reward"]).all() and e.library.num_clips == 4


def test_motion_id_is_a_fixed_size_clip_descriptor():
    """Same width for 1 or 3 clips; an unseen clip gets its own (non-zero) descriptor, not a zero one-hot."""
    from xmorph.spec import load_robot
    from xmorph.track.reference import ReferenceLibrary

    spec = load_robot("go2")
    walk, trot = synthetic_clip(spec, "walk", 3.0, 50.0), synthetic_clip(spec, "trot", 3.0, 50.0, seed=1)
    one, two = ReferenceLibrary([walk], spec, 50.0), ReferenceLibrary([walk, trot, walk], spec, 50.0)
    width = len(ReferenceLibrary.DESCRIPTOR)
    assert one.descriptor.shape == (1, width) and two.descriptor.shape == (3, width)
    assert torch.equal(one.descriptor[0], two.descriptor[2]) and not torch.equal(two.descriptor[0], two.descriptor[1])
    assert two.descriptor[1].abs().sum() > 0
    fake = SimpleNamespace(library=two, clip=torch.tensor([1, 0]), phase=lambda: torch.tensor([0.0, 0.5]))
    x = T.OBSERVATIONS["motion_id"](fake)
    assert x.shape == (2, len(ReferenceLibrary.DESCRIPTOR) + 1) and torch.equal(x[0, :-1], two.descriptor[1])


def test_joint_damping_override_sets_the_model_joints(cfg):
    from xmorph.track.env import TrackingEnv

    default = TrackingEnv(load_track_config(RECIPE, overrides=SMALL), seed=0)
    assert default.model.dof_damping[default.robot.dof_index].tolist() == [2.0] * 12     # the Go2 MJCF's figure
    e = TrackingEnv(load_track_config(RECIPE, overrides={**SMALL, "env": {**SMALL["env"], "joint_damping": 0.1}}), seed=0)
    assert e.model.dof_damping[e.robot.dof_index].tolist() == pytest.approx([0.1] * 12)
    assert e.model.dof_damping[:6].tolist() == default.model.dof_damping[:6].tolist()     # the free joint is left alone
    with pytest.raises(SpecError, match="joint_damping"):
        load_track_config(RECIPE, overrides={**SMALL, "env": {**SMALL["env"], "joint_damping": -1.0}})
