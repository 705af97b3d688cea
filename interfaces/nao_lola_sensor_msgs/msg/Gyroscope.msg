# Angular velocity of the torso in the IMU frame [rad/s] (x forward, y left, z up).
float32 x
float32 y
float32 z
