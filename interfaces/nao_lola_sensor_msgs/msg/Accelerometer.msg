# Specific force in the torso IMU frame [m/s^2] (x forward, y left, z up; about
# +9.8 on z while standing).
float32 x
float32 y
float32 z
