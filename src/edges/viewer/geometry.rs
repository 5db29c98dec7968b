//! The shapes the viewer draws, in the map frame: footprint outlines, LiDAR
//! endpoints, covariance ellipses and a colour scale. Pure functions, so the
//! geometry is tested apart from Rerun.

use crate::base::pose::Pose2;
use crate::msg::LaserScan;
use crate::robot::Footprint;

/// The footprint rectangle at `pose`, closed (five corners, the first repeated).
pub fn footprint_outline(footprint: &Footprint, pose: &Pose2) -> Vec<[f32; 2]> {
    let corners = [
        (footprint.max_x, footprint.max_y),
        (footprint.min_x, footprint.max_y),
        (footprint.min_x, footprint.min_y),
        (footprint.max_x, footprint.min_y),
        (footprint.max_x, footprint.max_y),
    ];
    corners
        .iter()
        .map(|&(x, y)| to_f32(pose.transform_point(x, y)))
        .collect()
}

/// The heading arrow of `pose`: from the pose forward by `length`, m.
pub fn heading_tip(pose: &Pose2, length: f64) -> [f32; 2] {
    to_f32(pose.transform_point(length, 0.0))
}

/// The scan's returns placed in the map from the sensor at `base` ⊕ `mount`:
/// beam i points at `angle_min + i·angle_increment` in the sensor frame; a
/// range of 0 (no return) or outside `[range_min, range_max]` is skipped.
pub fn scan_points(scan: &LaserScan, base: &Pose2, mount: &Pose2) -> Vec<[f32; 2]> {
    let sensor = base.compose(mount);
    scan.ranges
        .iter()
        .enumerate()
        .filter(|&(_, &r)| r >= scan.range_min && r <= scan.range_max && r > 0.0)
        .map(|(i, &r)| {
            let a = f64::from(scan.angle_min) + i as f64 * f64::from(scan.angle_increment);
            let r = f64::from(r);
            to_f32(sensor.transform_point(r * a.cos(), r * a.sin()))
        })
        .collect()
}

/// The `k`-sigma ellipse of the 2×2 position covariance `[[xx, xy], [xy, yy]]`
/// about `(cx, cy)`, as a closed polygon of `segments` sides.
pub fn covariance_ellipse(
    centre: (f64, f64),
    cov: [[f64; 2]; 2],
    k: f64,
    segments: usize,
) -> Vec<[f32; 2]> {
    let (a, b, c) = (cov[0][0], cov[0][1], cov[1][1]);
    // Eigen-decomposition of a symmetric 2×2 matrix in closed form.
    let mean = 0.5 * (a + c);
    let spread = (0.25 * (a - c).powi(2) + b * b).sqrt();
    let major = (mean + spread).max(0.0).sqrt() * k;
    let minor = (mean - spread).max(0.0).sqrt() * k;
    let angle = 0.5 * (2.0 * b).atan2(a - c);
    let (s, co) = angle.sin_cos();
    (0..=segments)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / segments as f64;
            let (u, v) = (major * t.cos(), minor * t.sin());
            to_f32((centre.0 + co * u - s * v, centre.1 + s * u + co * v))
        })
        .collect()
}

/// A perceptual blue → green → yellow scale (viridis control points) at
/// `t` in [0, 1] (clamped; a NaN gives the low end).
pub fn colour_scale(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let pos = t * (STOPS.len() - 1) as f64;
    let i = (pos.floor() as usize).min(STOPS.len() - 2);
    let f = pos - i as f64;
    let mix = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    [mix(0), mix(1), mix(2)]
}

fn to_f32((x, y): (f64, f64)) -> [f32; 2] {
    [x as f32, y as f32]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_axes_follow_the_covariance() {
        // Variances 4 and 1 (σ 2 and 1), rotated by 30°.
        let th = 30f64.to_radians();
        let (s, c) = th.sin_cos();
        let (l1, l2) = (4.0, 1.0);
        let cov = [
            [c * c * l1 + s * s * l2, c * s * (l1 - l2)],
            [c * s * (l1 - l2), s * s * l1 + c * c * l2],
        ];
        let poly = covariance_ellipse((1.0, 2.0), cov, 2.0, 360);
        let far = poly
            .iter()
            .map(|p| (f64::from(p[0]) - 1.0).hypot(f64::from(p[1]) - 2.0))
            .fold(0.0, f64::max);
        let near = poly
            .iter()
            .map(|p| (f64::from(p[0]) - 1.0).hypot(f64::from(p[1]) - 2.0))
            .fold(f64::INFINITY, f64::min);
        assert!((far - 4.0).abs() < 1e-3, "2σ major half-axis {far}");
        assert!((near - 2.0).abs() < 1e-3, "2σ minor half-axis {near}");
        // The first vertex lies on the major axis, at 30°.
        let a = (f64::from(poly[0][1]) - 2.0).atan2(f64::from(poly[0][0]) - 1.0);
        assert!((a - th).abs() < 1e-4, "major axis at {a} rad");
    }

    #[test]
    fn footprint_turns_with_the_pose() {
        let f = Footprint {
            min_x: -0.2,
            max_x: 0.1,
            min_y: -0.15,
            max_y: 0.15,
        };
        let outline = footprint_outline(&f, &Pose2::new(1.0, 1.0, std::f64::consts::FRAC_PI_2));
        // The front-left corner (0.1, 0.15) turns to (1 − 0.15, 1 + 0.1).
        assert!((outline[0][0] - 0.85).abs() < 1e-6 && (outline[0][1] - 1.1).abs() < 1e-6);
        assert_eq!(outline.first(), outline.last());
    }

    #[test]
    fn colour_scale_ends_and_clamps() {
        assert_eq!(colour_scale(0.0), [68, 1, 84]);
        assert_eq!(colour_scale(1.0), [253, 231, 37]);
        assert_eq!(colour_scale(2.0), colour_scale(1.0));
        assert_eq!(colour_scale(f64::NAN), colour_scale(0.0));
    }
}
