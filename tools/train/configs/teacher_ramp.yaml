# Stage six of the pipe teacher, the shipped one (docs/training.md, "Settled training, and the command
# ramp"): stage five's networks (its iteration 618, the run's last), settled starts and the speed
# command ramped at 1 m/s^2 as burrow-controller's command shaper ramps it (env.command_accel).
#   tools/train/teacher.py train --config tools/train/configs/teacher_ramp.yaml --out RUN
#   tools/train/teacher.py export RUN --out config/policies/go2_pipe_teacher
extends: teacher_settle.yaml
seed: 17
env: {command_accel: 1.0}
model: {initial_weights: runs/teacher_stage5_run}
train: {iterations: 138}
