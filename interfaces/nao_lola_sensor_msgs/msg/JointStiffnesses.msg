# Stiffness of every joint (0 to 1), indexed by JointIndexes.
float32[25] stiffnesses
