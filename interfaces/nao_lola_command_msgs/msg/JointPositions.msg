# Position targets [rad] for some joints: positions[i] is the target of joint indexes[i]
# (JointIndexes); both arrays have the same length.
uint8[] indexes
float32[] positions
