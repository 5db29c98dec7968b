# A 2-D grid map: row-major from the origin, occupancy 0..100, -1 unknown.
std_msgs/Header header
MapMetaData info
int8[] data
