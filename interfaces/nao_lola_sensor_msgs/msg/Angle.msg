# Torso attitude computed by the inertial board [rad]: x roll, y pitch.
float32 x
float32 y
