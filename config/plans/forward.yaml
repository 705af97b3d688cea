# Walk straight ahead: 0.05 m per step, feet side by side at the end.
# Steps 0 and 1 are the feet on the ground (left then right); the left foot swings first.
# Durations default to the gait: step 1's ds_duration = initial_double_support_duration,
# the others double_support_duration / single_support_duration.
start_time: 0.0
frame_id: world
steps:
  - {side: left, x: 0.0, y: 0.05}
  - {side: right, x: 0.0, y: -0.05}
  - {side: left, x: 0.05, y: 0.05}
  - {side: right, x: 0.10, y: -0.05}
  - {side: left, x: 0.15, y: 0.05}
  - {side: right, x: 0.20, y: -0.05}
  - {side: left, x: 0.25, y: 0.05}
  - {side: right, x: 0.25, y: -0.05}
