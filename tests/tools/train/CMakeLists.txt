# tools/train (the pipe teacher's and the depth student's trainers, Python): Debian's python3 with
# torch, the batch environment's module (target burrow_sim_py) and burrow-infer. Like sim_batch_env_python, these
# run after a full build (ctest cannot depend on targets) and not under the sanitizers (an ASan
# module cannot load into python3). Each test trains the tiny configuration (seconds).
set(BURROW_TRAIN_TESTS
  teacher_end_to_end   # train, log, plots, eval, export; ONNX in burrow's engine vs torch
  teacher_resume       # N straight == N/2, stop, resume, N/2, bit for bit; the episode replay (settled too)
  teacher_warm_start   # iteration 0 acts as the blind walker
  teacher_initial_weights  # a new run starts every network from another run's checkpoint
  student_end_to_end   # tiny teacher, DAgger with depth, log, learning, export vs torch in burrow's engine, eval
  student_resume       # N straight == N/2, stop, resume, N/2, bit for bit (buffer, GRU state, preprocessors)
  student_depth_input  # the binding vs tools/depth_reference.py; buffer images == the controller's preprocessing
  action_mapping       # targets clamped to the joint limits as burrow-controller clamps them
  curriculum           # per-level forms (all levels, until, from..until), level moves
  teacher_eval         # eval trials start at jittered yaws and places (eval.spawn_yaw, spawn_jitter), identical at 0
  standing_episodes    # env.stand_share: commanded 0, their own velocity term, levels untouched, counted apart
  settle_episodes      # env.settle: a share starts from the controller's Stand stance; the eval settles all
  command_ramp         # env.command_accel: the speed command ramps up as the controller's shaper ramps it
  stuck_episodes       # env.stuck: no progress for its seconds ends a walking episode, terminal; resumes replay it
  config               # `extends`: merged over the named file, errors name the file; stage eight = the shipped config
  rewards)             # the weighted total, and rewards.only_positive's clip at 0
foreach(name ${BURROW_TRAIN_TESTS})
  add_test(NAME train_${name}
    COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py $<TARGET_FILE_DIR:burrow_sim_py>
            $<TARGET_FILE:burrow-infer> ${PROJECT_BINARY_DIR}/tests/train/${name} -v)
endforeach()
set_tests_properties(train_teacher_end_to_end train_teacher_resume train_student_end_to_end train_student_resume
  train_student_depth_input train_action_mapping train_curriculum train_teacher_eval train_teacher_initial_weights
  train_standing_episodes train_settle_episodes train_command_ramp train_stuck_episodes train_config train_rewards
  PROPERTIES LABELS integration TIMEOUT 300)
set_tests_properties(train_teacher_warm_start PROPERTIES LABELS golden TIMEOUT 120)
