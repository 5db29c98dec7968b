//! AMCL parameters under their ROS names, with the TurtleBot3 defaults.
//!
//! Defaults are the TurtleBot3 column of the shared reference
//! `turtlebot3-facts.md` §6 (ROS 1 `turtlebot3_navigation/launch/amcl.launch`),
//! falling back to the ROS 1 amcl default where that launch file sets nothing
//! (`kld_z`, `laser_min_range`, the initial covariances). Nav2's waffle_pi file
//! differs in particle count (500/2000), `kld_err` (0.05), `update_min_d`
//! (0.25 m), `laser_max_beams` (60) and the odometry alphas (0.2); set those
//! fields to reproduce it.
//!
//! One deliberate departure: `laser_model_type` defaults to the product
//! likelihood field, not amcl's `1 + Σ pz³`. With the cube sum and the TB3
//! values (σ_hit 0.2 m, z_rand 0.5, odometry alphas 0.1) a scan barely
//! separates poses 10 cm apart (weights differ by about 25 %) while each
//! update's motion noise spreads the cloud by about 6 cm, so in the apartment
//! the estimate settles at 5–6 cm RMSE after tens of seconds; the product
//! gives under 1.5 cm within 5 s with every other value as TB3. Set
//! `laser_model_type = "likelihood_field"` for amcl's behaviour.

use serde::{Deserialize, Serialize};

use crate::services::localize::likelihood::LaserModel;

/// Parameters of the particle filter, the odometry model and the laser model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AmclParams {
    /// Fewest particles the KLD sampling keeps (TB3: 500).
    pub min_particles: usize,
    /// Most particles (TB3: 3000).
    pub max_particles: usize,
    /// KLD bound on the error between the sample and true posterior (TB3: 0.02).
    pub kld_err: f64,
    /// The standard-normal quantile of the KLD bound, used directly as amcl
    /// does (amcl default 0.99; TB3 leaves it unset).
    pub kld_z: f64,
    /// Translation (by odometry) that triggers a filter update, m (TB3: 0.2).
    pub update_min_d: f64,
    /// Rotation (by odometry) that triggers a filter update, rad (TB3: 0.2).
    pub update_min_a: f64,
    /// Filter updates between resamplings (TB3: 1).
    pub resample_interval: u32,
    /// Decay rate of the slow average weight for recovery; 0 disables (TB3: 0).
    pub recovery_alpha_slow: f64,
    /// Decay rate of the fast average weight for recovery; 0 disables (TB3: 0).
    pub recovery_alpha_fast: f64,
    /// Beams used from each scan, evenly subsampled (TB3: 180).
    pub laser_max_beams: usize,
    /// Shortest range used, m; ≤ 0 takes the scan's `range_min` (amcl: −1).
    pub laser_min_range: f64,
    /// Longest range used, m; ≤ 0 takes the scan's `range_max` (TB3: 3.5).
    pub laser_max_range: f64,
    /// Distance at which the likelihood field stops growing, m (TB3: 2.0).
    pub laser_likelihood_max_dist: f64,
    /// How the beams combine into a weight: `likelihood_field_product`
    /// (`Π pz`, the default here) or `likelihood_field` (amcl's `1 + Σ pz³`,
    /// the TB3 setting; see the module notes).
    pub laser_model_type: LaserModel,
    /// Weight of the hit (Gaussian) part of the laser model (TB3: 0.5).
    pub z_hit: f64,
    /// Weight of the uniform random part of the laser model (TB3: 0.5).
    pub z_rand: f64,
    /// σ of the hit part, m (TB3: 0.2).
    pub sigma_hit: f64,
    /// Rotation noise from rotation (TB3: 0.1).
    pub odom_alpha1: f64,
    /// Rotation noise from translation (TB3: 0.1).
    pub odom_alpha2: f64,
    /// Translation noise from translation (TB3: 0.1).
    pub odom_alpha3: f64,
    /// Translation noise from rotation (TB3: 0.1).
    pub odom_alpha4: f64,
    /// Initial pose x in `map`, m.
    pub initial_pose_x: f64,
    /// Initial pose y in `map`, m.
    pub initial_pose_y: f64,
    /// Initial pose yaw in `map`, rad.
    pub initial_pose_a: f64,
    /// Initial x variance, m² (amcl: 0.5²).
    pub initial_cov_xx: f64,
    /// Initial y variance, m² (amcl: 0.5²).
    pub initial_cov_yy: f64,
    /// Initial yaw variance, rad² (amcl: (π/12)²).
    pub initial_cov_aa: f64,
    /// Start with particles spread uniformly over the free cells instead of
    /// around the initial pose (amcl's `global_localization` service).
    pub global_localization: bool,
    /// `base_scan` in `base_footprint`: x, y (m) and yaw (rad). ROS reads it
    /// from tf; the Waffle's URDF puts the LDS-01 at x = −0.064 m.
    pub laser_pose: [f64; 3],
    /// Correct each beam for the robot's motion during the sweep, from
    /// odometry (not in amcl, which treats the scan as instantaneous). The
    /// LDS-01 sweeps for 0.2 s; at 0.3 rad/s that skews a scan by 3.4°.
    pub deskew: bool,
    /// Take an occupied cell's surface to be its edge rather than its centre
    /// (true for maps rasterised conservatively from geometry, as
    /// `plan::raster` does; false for SLAM maps, as amcl assumes).
    pub map_surface_at_cell_edge: bool,
}

impl Default for AmclParams {
    fn default() -> Self {
        // TurtleBot3 column of turtlebot3-facts.md §6 (ROS 1 amcl.launch).
        AmclParams {
            min_particles: 500,
            max_particles: 3000,
            kld_err: 0.02,
            kld_z: 0.99,
            update_min_d: 0.2,
            update_min_a: 0.2,
            resample_interval: 1,
            recovery_alpha_slow: 0.0,
            recovery_alpha_fast: 0.0,
            laser_max_beams: 180,
            laser_min_range: -1.0,
            laser_max_range: 3.5,
            laser_likelihood_max_dist: 2.0,
            laser_model_type: LaserModel::LikelihoodFieldProduct,
            z_hit: 0.5,
            z_rand: 0.5,
            sigma_hit: 0.2,
            odom_alpha1: 0.1,
            odom_alpha2: 0.1,
            odom_alpha3: 0.1,
            odom_alpha4: 0.1,
            initial_pose_x: 0.0,
            initial_pose_y: 0.0,
            initial_pose_a: 0.0,
            initial_cov_xx: 0.5 * 0.5,
            initial_cov_yy: 0.5 * 0.5,
            initial_cov_aa: (std::f64::consts::PI / 12.0).powi(2),
            global_localization: false,
            laser_pose: [-0.064, 0.0, 0.0],
            deskew: true,
            map_surface_at_cell_edge: true,
        }
    }
}

/// Where these parameters sit in a scenario file.
const SECTION: &str = "localization.amcl";

impl AmclParams {
    /// Checks every value (the numbers against the bounds registry);
    /// returns the offending field and the problem.
    pub fn check(&self) -> Result<(), (String, String)> {
        let err = |f: &str, m: String| Err((f.to_string(), m));
        crate::base::bounds::check_section(SECTION, self).map_err(|v| {
            let field = v.field.strip_prefix(SECTION).unwrap_or(&v.field);
            (field.trim_start_matches('.').to_string(), v.message)
        })?;
        if self.recovery_alpha_slow > 0.0 && self.recovery_alpha_fast <= self.recovery_alpha_slow {
            return err(
                "recovery_alpha_fast",
                format!(
                    "must exceed recovery_alpha_slow ({}) when recovery is on, got {}",
                    self.recovery_alpha_slow, self.recovery_alpha_fast
                ),
            );
        }
        if self.z_hit + self.z_rand <= 0.0 {
            return err("z_hit", "z_hit + z_rand must be positive".into());
        }
        if self.laser_min_range > 0.0
            && self.laser_max_range > 0.0
            && self.laser_min_range >= self.laser_max_range
        {
            return err(
                "laser_min_range",
                format!(
                    "must be below laser_max_range ({}), got {}",
                    self.laser_max_range, self.laser_min_range
                ),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_and_bad_values_are_named() {
        assert_eq!(AmclParams::default().check(), Ok(()));
        let bad = AmclParams {
            kld_err: 0.0,
            ..AmclParams::default()
        };
        assert_eq!(bad.check().unwrap_err().0, "kld_err");
        let bad = AmclParams {
            max_particles: 10,
            ..AmclParams::default()
        };
        assert_eq!(bad.check().unwrap_err().0, "max_particles");
    }
}
