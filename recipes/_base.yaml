# Shared by every recipe (`extends: _base.yaml`): the pipeline sections other than the tracker, and
# the demo / quick profiles of those sections. Files starting with "_" are partial recipes: `xmorph
# spec check` skips them and they cannot be run on their own.
library:                         # unpaired training motion of both embodiments
  source_minutes: 10.0           # synthesized G1 motion
  target_minutes: 10.0           # synthesized Go2 motion
  source_files: []               # + real G1 clips (CSV/pkl/npz, any importable format)
retarget: {}                     # paper Table 8 sizes, Table 6 weights for this task (xmorph.retarget.config)
correct:                         # paper Table 9 (xmorph.correct.config) plus three terms of ours (docs/corrector.md,
  loss:                          # "Beyond Table 9"): moving feet lift or stop, some foot always down, slow feet land
    scuffing: 2.0                # the locomotion recipes set 0: on walks it lifts every foot (docs/corrector.md, "Hovering")
    support: 10.0
    grounding: 300.0
    smooth_joint_acc: 0.15       # 3 × Table 9: keeps the joint-acc. bar when the retargeter steps at the human's pace
  contact: {contact_speed: 0.1, own_contact: true}
causal:                          # paper Table 7 (xmorph.causal.config), plus the root-height channel: integrated
  model: {target_height: true}   # from v_z the live references sink or float and glide (docs/streaming.md, "Root height")
ablation:                        # `xmorph run R --stages ablation` only: the paper's Table 2 ablation (docs/tracking.md)
  seeds: [1, 2, 3]               # a pair of teachers (raw / corrected references) per PPO seed: one pair moves ±20 %
  iterations: 0                  # PPO iterations per teacher (0: track.ppo.iterations); no wall-time limit
profiles:
  smoke:                         # every stage tiny (1–2 minutes on a 2-core CPU): proves the stages connect (tests, docs)
    library: {source_minutes: 1.0, target_minutes: 1.0}
    retarget:
      model: {ff_dim: 64, dis_hidden: 32, dis_layers: 2}
      train: {batch_size: 16, window: 32, stride: 16, steps: 30, val_every: 15, ckpt_every: 15, log_every: 5,
              threads: 1}
    correct:
      model: {hidden: 48, num_blocks: 3}
      train: {epochs: 2, max_frames: 240, threads: 1}
    causal:
      train: {steps: 40, batch_size: 32, val_every: 20, ckpt_every: 20, threads: 1}
    ablation: {seeds: [1], iterations: 2}
  demo:                          # the embedded default (`make demo`): the quick presets, sized to ≤ 20 min in all;
    extends: quick               # every training stage is capped by wall time too (a slow host trains fewer steps):
    library: {source_minutes: 6.0, target_minutes: 6.0}   # 300 + 90 + 90 s here, teacher 400 s + student 120 s
    retarget:
      train: {steps: 600, val_every: 200, ckpt_every: 200, time_budget_s: 300.0}
    correct:
      train: {time_budget_s: 90.0}
    causal:
      train: {steps: 400, time_budget_s: 90.0}
  quick:                         # this CPU: ≤ 15 min per training stage; the stages' own "quick" presets
    retarget:                    # (xmorph.retarget.config / xmorph.correct.config PROFILES) apply underneath
      train: {threads: 1}
    correct:
      train: {threads: 1}
    causal:
      train: {steps: 1500, threads: 1}
    ablation: {iterations: 600, workers: 2}   # ≈ 25 min per pair with both cores
