# An estimate of a position and velocity in free space.
# The pose is in header.frame_id, the twist in child_frame_id.
std_msgs/Header header
string child_frame_id
geometry_msgs/PoseWithCovariance pose
geometry_msgs/TwistWithCovariance twist
