# Measured angle of every joint [rad], indexed by JointIndexes.
float32[25] positions
