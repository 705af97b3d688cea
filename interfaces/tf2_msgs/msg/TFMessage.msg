# The transforms of one /tf (or /tf_static) publication.
geometry_msgs/TransformStamped[] transforms
