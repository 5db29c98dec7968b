# The magnetic field at a point, in tesla, in the frame of the header.
std_msgs/Header header
geometry_msgs/Vector3 magnetic_field
float64[9] magnetic_field_covariance
