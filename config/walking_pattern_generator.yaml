# walking_pattern_generator: node-only parameters (the core parameters are in walking_mpc.yaml).
# Load both: --ros-args --params-file walking_mpc.yaml --params-file walking_pattern_generator.yaml
walking_pattern_generator:
  ros__parameters:
    state_timeout: 0.3  # [s] com_state / zmp_measured older than this are dropped
    plan_file: ''       # footstep plan walked from start-up, e.g. 'plans/forward.yaml'; '' = stand
    cmd_vel_timeout: 0.5  # [s] a velocity goal older than this stops the walk; 0 = never
    wait_for_estimate: true  # start at the first com_state (diagnostics only before)
    autostart: true  # configure and activate at start-up (false: a managed node driven by transitions)
    lead_lateness: 0.5    # a tick later than this fraction of T plans the next sample
    max_plan_steps: 500   # footstep plans with more steps are refused (before deserialisation)
    input_depth: 50       # com_state / zmp_measured kept between two ticks (read-only)
    cmd_vel_max_linear: 1.0   # [m/s] a cmd_vel faster than this is refused as implausible
    cmd_vel_max_angular: 3.0  # [rad/s] a cmd_vel turning faster than this is refused
    notice_hold: 2.0      # [s] a drop, stall, clamp ... keeps /diagnostics at WARN this long
    time_jump: 1.0        # [s] ROS time moving on more than this (or back): re-initialise at the next estimate
    estimator:            # pairing and innovation gating of the estimates (walking_mpc.estimation)
      history: 0.5                # [s] estimates kept
      zmp_pair_tolerance: 0.002   # [s] a ZMP this close to a CoM stamp is of the same instant
      zmp_max_gap: 0.05           # [s] largest gap of the two ZMPs interpolated at a CoM stamp
      future_tolerance: 0.02      # [s] stamps later than now by more are refused
      innovation_position: 0.008  # [m] largest |c - c_pred| accepted from one estimate
      innovation_velocity: 0.12   # [m/s] largest |c' - c'_pred| accepted from one estimate
      innovation_acceleration: 0.3  # [m/s^2] largest |c'' - c''_pred| accepted from one estimate
      innovation_blend: 0.3       # blended: x_pred + 0.3 / r (x - x_pred), r in gates
      innovation_reject_ratio: 5.0  # innovations beyond this many gates are rejected
      innovation_timeout: 0.3     # [s] a disagreement this long is believed
      reinit_distance: 0.05       # [m] a believed jump beyond this re-initialises the feet
      consistency_window: 0.1     # [s] a velocity the positions of this window contradict ...
      consistency_tolerance: 0.008  # [m] ... by more than this is replaced by theirs
      resync_gap: 0.5             # [s] after a gap this long a disagreeing estimate: stand, re-initialise
    plausibility:         # a plan breaking these is replaced by the stand-still plan (ERROR)
      horizon: 0.3                # [s] the CoM bounds apply to the plan's first 0.3 s
      max_com_distance: 0.5       # [m] CoM from the nearest foot on the ground
      max_com_velocity: 2.0       # [m/s] CoM speed
      max_step_distance: 0.5      # [m] between consecutive footsteps
