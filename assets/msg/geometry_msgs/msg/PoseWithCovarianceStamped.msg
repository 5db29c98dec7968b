# An estimated pose with a reference frame and timestamp.
std_msgs/Header header
PoseWithCovariance pose
