//! A timed route's corners for a follower. A taut pull (`plan::waypoints`)
//! would cut a route's detours, and a detour is how a robot steps aside
//! for another; so the route is simplified by Douglas–Peucker (Douglas &
//! Peucker 1973, Cartographica 10) instead: a stretch becomes one straight
//! leg only when every position on it is within the tolerance of the leg
//! and the leg keeps line of sight over traversable cells.

use crate::base::shapes::segment_distance as to_segment;
use crate::services::plan::waypoints::line_of_sight;
use crate::world::grid::OccupancyGrid;

/// The indices of `points` kept as corners (the first and the last
/// always), every other point within `tolerance` of the legs between them.
pub fn corners(grid: &OccupancyGrid, points: &[(f64, f64)], tolerance: f64) -> Vec<usize> {
    if points.len() < 2 {
        return (0..points.len()).collect();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0, points.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let (far, dist) = (i + 1..j)
            .map(|k| (k, to_segment(points[k], points[i], points[j])))
            .fold((i + 1, -1.0), |best, c| if c.1 > best.1 { c } else { best });
        let seen = match (
            grid.world_to_cell(points[i].0, points[i].1),
            grid.world_to_cell(points[j].0, points[j].1),
        ) {
            (Some(a), Some(b)) => line_of_sight(grid, a, b),
            _ => false,
        };
        if dist > tolerance || !seen {
            // A straight run out of sight splits in its middle.
            let split = if dist > tolerance { far } else { (i + j) / 2 };
            keep[split] = true;
            stack.push((i, split));
            stack.push((split, j));
        }
    }
    (0..points.len()).filter(|&k| keep[k]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::grid::FREE;

    #[test]
    fn a_detour_out_and_back_keeps_its_far_point_and_a_line_keeps_none() {
        let g = OccupancyGrid::new(40, 40, 0.1, 0.0, 0.0, FREE).unwrap();
        let line: Vec<(f64, f64)> = (0..10).map(|k| (0.5 + 0.1 * k as f64, 1.0)).collect();
        assert_eq!(corners(&g, &line, 0.05), vec![0, 9]);
        // East, out north, back south, on east: the turn north stays.
        let mut detour: Vec<(f64, f64)> = (0..5).map(|k| (0.5 + 0.1 * k as f64, 1.0)).collect();
        detour.extend((1..5).map(|k| (0.9, 1.0 + 0.1 * k as f64)));
        detour.extend((0..4).rev().map(|k| (0.9, 1.0 + 0.1 * k as f64)));
        detour.extend((1..5).map(|k| (0.9 + 0.1 * k as f64, 1.0)));
        let kept = corners(&g, &detour, 0.05);
        let far = detour.iter().position(|p| p.1 > 1.35).unwrap();
        assert!(kept.contains(&far), "{kept:?}");
        for k in 0..detour.len() {
            let near = kept
                .windows(2)
                .any(|w| to_segment(detour[k], detour[w[0]], detour[w[1]]) <= 0.05 + 1e-9);
            assert!(near, "point {k} strays from the legs");
        }
    }
}
