# Stage two of the shipped pipe teacher (config/policies/go2_pipe_teacher; docs/training.md, "The
# clamp-safe teacher"): the entrance step and the seed's wall friction first, at r 0.5 m, and only
# then the narrowing. Levels 0-3 are all r 0.5 m with the step 0 / 0.03 / 0.07 / 0.1 m and the wall
# friction 0.8 / 0.6 / 0.4 / 0.2; from level 3 on the step is 0.1 m and the friction 0.2, and levels
# 4-9 narrow 0.45 -> 0.2 m with 1 -> 4 obstacles. teacher.yaml's curriculum narrowed the pipe while
# the step grew and stalled at its level 3 (r 0.4 m with the full step) under the joint clamp.
# Warm start: stage one, teacher.yaml stopped at iteration 1197 and exported:
#   tools/train/teacher.py train --config tools/train/configs/teacher.yaml --out runs/teacher_stage1_run --stop-at 1197
#   tools/train/teacher.py export runs/teacher_stage1_run --out runs/teacher_stage1
# then this file: 1400 iterations, ~40 min alone on 2 cores (2600 were worse: docs/training.md).
extends: teacher.yaml
seed: 3
warm_start: runs/teacher_stage1
curriculum: {radius: [0.5, 0.2, 3, 9], obstacles: [0, 4, 3, 9], wall_friction: [0.8, 0.2, 3]}
train: {iterations: 1400}
