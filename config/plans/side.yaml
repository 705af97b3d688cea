# Side steps to the left: the left foot widens by 0.03 m, the right foot closes to the nominal
# width 0.1 m, with slower steps (single support 0.5 s, double support 0.3 s).
start_time: 0.0
frame_id: world
steps:
  - {side: left, x: 0.0, y: 0.05}
  - {side: right, x: 0.0, y: -0.05}
  - {side: left, x: 0.0, y: 0.08, ss_duration: 0.5, ds_duration: 0.3}
  - {side: right, x: 0.0, y: -0.02, ss_duration: 0.5, ds_duration: 0.3}
  - {side: left, x: 0.0, y: 0.11, ss_duration: 0.5, ds_duration: 0.3}
  - {side: right, x: 0.0, y: 0.01, ss_duration: 0.5, ds_duration: 0.3}
