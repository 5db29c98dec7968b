# A pose with a reference frame and timestamp.
std_msgs/Header header
Pose pose
