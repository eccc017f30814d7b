# Stage seven of the pipe teacher, the shipped one (docs/training.md, "Stage seven: the overspeed
# cost, from r 0.5 m again"): stage six's networks (its iteration 138, the run's last), the
# curriculum over r 0.5 -> 0.2 m again (stage three's levels; stages four to six trained 0.4 -> 0.2 m),
# and the overspeed cost: linear_velocity saturates at the command, and stage six walked at ~1 m/s
# when told 0.5. Every checkpoint is kept, since burrow-eval picks the one to ship (iteration 609).
#   tools/train/teacher.py train --config tools/train/configs/teacher_overspeed.yaml --out runs/teacher_stage7_run
#   tools/train/teacher.py export runs/teacher_stage7_run --out config/policies/go2_pipe_teacher
extends: teacher_ramp.yaml
seed: 19
curriculum: {radius: [0.5, 0.2], initial_max_level: 6}
rewards: {weights: {overspeed: -2.0}}
model: {initial_weights: runs/teacher_stage6_run}
train: {iterations: 609, checkpoint_minutes: 3.0, keep_checkpoints: 1000}
