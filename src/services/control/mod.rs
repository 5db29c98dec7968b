//! Control services: path followers and the LiDAR obstacle stop. Each is a
//! plain struct fed with poses (from a localizer) and scans; each returns a
//! `geometry_msgs/Twist`. None of them sees the simulator.

pub mod event;
pub mod mode;
pub mod navigator;
pub mod obstacle_stop;
pub mod pure_pursuit;
pub mod rotate_then_drive;
pub mod teleop;
