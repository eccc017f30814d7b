# Stage eight of the pipe teacher, the shipped one (docs/training.md, "The stand-up start, standing
# eval trials and stuck episodes"): stage seven's networks (its iteration 609), the curriculum's
# radius down to 0.2 m by level 6 so that r 0.2 m is trained without obstacles (obstacles from level 6
# on, as before), and env.stuck: a walking episode that made no 0.1 m of progress in 4 s ends there,
# terminal, as burrow-eval's stuck rule ends a trial (stage seven stopped in front of most r 0.2 m
# entrances). Every checkpoint is kept; burrow-eval picked iteration 296.
#   tools/train/teacher.py train --config tools/train/configs/teacher_stuck.yaml --out runs/teacher_stage8_run
#   tools/train/teacher.py export runs/teacher_stage8_run --out config/policies/go2_pipe_teacher
extends: teacher_overspeed.yaml
seed: 20
env: {stuck: {seconds: 4.0, distance: 0.1}}
curriculum: {radius: [0.5, 0.2, 0, 6], initial_max_level: 4}
model: {initial_weights: runs/teacher_stage7_run}
train: {iterations: 296}
