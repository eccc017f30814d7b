# Stage four of the pipe teacher (docs/training.md, "Negative steps"): stage three's export
# (teacher_narrow.yaml, iteration 634) fine-tuned with each step's reward clipped at 0
# (rewards.only_positive) and 15 % standing episodes, the radius narrowing 0.4 -> 0.2 m over the ten
# levels. About 2.9 s an iteration alone on 2 cores.
#   tools/train/teacher.py export runs/teacher_stage3_run --out runs/teacher_stage3
#   tools/train/teacher.py train --config tools/train/configs/teacher_clip_stand.yaml --out runs/teacher_stage4_run
extends: teacher_narrow.yaml
seed: 13
warm_start: runs/teacher_stage3
env:
  scenario_overrides: {robot: {spawn_jitter: {x: 0.1, y: 0.02}}}  # burrow-eval's (config/eval/table3_radii.yaml)
  stand_share: 0.15
curriculum: {radius: [0.4, 0.2], initial_max_level: 4}
rewards: {only_positive: true}
train: {iterations: 418}
