//! Localization behind one interface, chosen by name: `odom` (firmware
//! odometry alone), `amcl` (a particle filter in the style of ROS amcl /
//! nav2_amcl, published at its updates), `fused` (odometry at full rate
//! corrected by every AMCL update), `magnetic` (the same filter weighted
//! by the magnetometer against a GP field map, published at odometry rate)
//! and `magnetic-slam` (an EKF of the pose and the field without a prior
//! map). AMCL with `[localization.magnetic]` multiplies the beam and field
//! likelihoods.
//!
//! Localizers are services (DESIGN §2): they see only messages (`/odom`,
//! `/scan`, `/magnetic_field`), never the simulator, and take their time
//! from the stamps. Each publishes a [`estimate::PoseEstimate`] in `map`.
//!
//! The parts, one concept a module: [`localizer`] (the interface),
//! [`kind`] (the localizers by name), [`config`] (the scenario's section),
//! [`factory`] (building one), [`params`] (the ROS parameters),
//! [`likelihood`] (the likelihood field), [`motion`] (the odometry model),
//! [`bins`] (KLD histogram and clusters), [`filter`] (the particle set),
//! [`challenge`] (a fresh cloud against the held one),
//! [`scan`] (beams and endpoints), [`history`] (odometry lookup),
//! [`amcl`] (the node logic), [`estimate`] (the published pose), the
//! localizers [`odom`] and [`fused`], [`magnetic`] (the field map and
//! the field's sensor model) and [`slam`] (the SLAM localizer).

pub mod amcl;
pub mod bins;
pub mod challenge;
pub mod config;
pub mod estimate;
pub mod factory;
pub mod filter;
pub mod fused;
pub mod history;
pub mod kind;
pub mod likelihood;
pub mod localizer;
pub mod magnetic;
pub mod motion;
pub mod odom;
pub mod params;
pub mod scan;
pub mod slam;
