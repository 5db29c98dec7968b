# A map of the magnetic field magnitude |B| on a grid, microtesla.
# Cells are row-major from info.origin, as in nav_msgs/OccupancyGrid; NaN where not mapped.
std_msgs/Header header
nav_msgs/MapMetaData info
float32[] magnitude_ut
float32[] std_ut
