# Stage five of the pipe teacher (docs/training.md, "Settled training, and the command ramp"): stage
# four's networks (its iteration 418, the run's last) trained on episodes that start, 80 % of them,
# from burrow-controller's Stand stance (env.settle). Action mapping and gains from stage three's export.
#   tools/train/teacher.py train --config tools/train/configs/teacher_settle.yaml --out runs/teacher_stage5_run
extends: teacher_clip_stand.yaml
seed: 16
env:
  settle: {share: 0.8, seconds: [1.0, 2.0]}
model: {initial_weights: runs/teacher_stage4_run}
train: {iterations: 618}
