# walking_pattern_generator: node-only parameters (the core parameters are in walking_mpc.yaml).
# Load both: --ros-args --params-file walking_mpc.yaml --params-file walking_pattern_generator.yaml
walking_pattern_generator:
  ros__parameters:
    state_timeout: 0.3  # [s] com_state / zmp_measured older than this are dropped
    plan_file: ''       # footstep plan walked from start-up, e.g. 'plans/forward.yaml'; '' = stand
