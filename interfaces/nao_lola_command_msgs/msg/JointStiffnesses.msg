# Stiffness (0 to 1) for some joints: stiffnesses[i] is that of joint indexes[i]
# (JointIndexes); both arrays have the same length.
uint8[] indexes
float32[] stiffnesses
