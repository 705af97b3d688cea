# Target poses of the left and right soles of a biped, relative to its torso (base) frame.
geometry_msgs/Pose l_sole
geometry_msgs/Pose r_sole
