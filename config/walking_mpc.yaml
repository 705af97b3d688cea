# walking_mpc generator parameters: the paper's Section VI values for NAO.
# Loaded by the nodes (--ros-args --params-file) and by `walking-mpc simulate --config`.
# zmp_bounds = (front, left, back, right) [m] = the paper's d_z = [0.04, 0.015, 0.02, 0.015].
walking_pattern_generator:
  ros__parameters:
    lipm:
      gravity: 9.8
      com_height: 0.26
      mass: 5.305
    mpc:
      sampling_period: 0.1
      horizon_steps: 15
      formulation: 'bounded'
      alpha: 150.0
      beta: 2000.0
      gamma: 1.0
      zmp_bounds: [0.04, 0.015, 0.02, 0.015]
      ds_margin: 0.002
      ff_mode: 'theta'
      theta_max: 0.85
      # theta_profile: []  # per double-support sample; empty (default) = linear (j+1)/(n+1)
      lock_time: 0.0
      solver: 'daqp'
      warm_start: true
      solver_tolerance: 1.0e-09
      max_iterations: 1000
      stop_after_failures: 5
      divergence_margin: 0.01
      step_timing: false  # true: a diverging plan may land the current swing sooner
      min_swing_duration: 0.2
      timing_margin: 0.1
      capture_innovation: 0.005  # [m] step timing: a push, steps placed by the capturability LP
      capture_fraction: 0.9
    penalty:
      l2_mu: 2000000.0
      l1_mu: 1000.0
      l1_xi: 4000.0
      l1_directions: [1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0]
      linf_mu: 1000.0
      linf_nu: 0.001
      linf_xi: 4000.0
      linf_directions: [1.0, 0.0, 0.0, 1.0]
    gait:
      single_support_duration: 0.4
      double_support_duration: 0.2
      initial_double_support_duration: 0.4
      step_width: 0.1
      safety_offset_x: 0.0
      safety_zone: [0.08, 0.04, 0.06, 0.02]
      max_step_length: 0.06
      max_step_back: 0.03
      max_step_lateral: 0.03
      max_step_yaw: 0.35
      step_height: 0.02
      frame_id: 'world'
