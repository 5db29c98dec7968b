//! A fleet's cooperative survey: the floor shared out among the robots, so
//! each surveys its own part and none needs another's to get about.
//!
//! Each free cell goes to the robot whose start is nearest along the floor
//! (8-connected path length), less that robot's weight; the weights are
//! tuned until every robot has about the same number of cells (the
//! balancing of DARP: Kapoutsis et al. 2017, "DARP: divide areas algorithm
//! for optimal multi-robot coverage path planning", J. Intell. Robot. Syst.
//! 86). A part so made is connected: the path from a robot's start to any
//! of its cells runs through its own cells only. So a robot that stays in
//! its part never crosses another's door.
//!
//! A robot's part then reaches an overlap (along the floor) into its
//! neighbours', so that the lanes either side of an edge meet (each lane
//! keeps a margin from the end of the floor it may drive, and the
//! magnetometer rides behind the wheels, which leaves a strip between two
//! parts that merely touch unsurveyed). Where the parts overlap, the
//! robots keep apart by their LiDAR stops and turn guards. Each part comes
//! back as the planning grid with every cell not in it closed, for the
//! robot's survey to plan its lanes and ways on.

use crate::services::fleet::route::STRAIGHT_TICKS;
use crate::services::fleet::spacetime::ticks_to_nearest;
use crate::world::grid::{Cell, OCCUPIED, OccupancyGrid};

/// Rounds of weight tuning.
const ROUNDS: usize = 200;
/// How far a round moves a weight, m per unit of relative imbalance.
const GAIN: f64 = 0.2;

/// The floor of `grid` shared out among robots starting at `starts`, each
/// part reaching `overlap` (m) into the others': one planning grid per
/// robot, in the order of `starts`, with every cell outside its part closed.
pub fn partition(grid: &OccupancyGrid, starts: &[(f64, f64)], overlap: f64) -> Vec<OccupancyGrid> {
    let metres = grid.resolution() / f64::from(STRAIGHT_TICKS);
    let distances: Vec<Vec<f64>> = starts
        .iter()
        .map(|&(x, y)| {
            let start = grid
                .world_to_cell(x, y)
                .and_then(|c| grid.nearest_traversable(c));
            let ticks = ticks_to_nearest(grid, &start.into_iter().collect::<Vec<_>>());
            ticks
                .iter()
                .map(|&t| {
                    if t == u32::MAX {
                        f64::INFINITY
                    } else {
                        f64::from(t) * metres
                    }
                })
                .collect()
        })
        .collect();
    let owner = balanced_owners(&distances, starts.len());
    (0..starts.len())
        .map(|robot| {
            let own: Vec<Cell> = owner
                .iter()
                .enumerate()
                .filter(|&(_, o)| *o == Some(robot))
                .filter_map(|(i, _)| grid.cell_at(i))
                .collect();
            let near = ticks_to_nearest(grid, &own);
            let mut part = grid.clone();
            for (i, &t) in near.iter().enumerate() {
                let reached = t != u32::MAX && (t == 0 || f64::from(t) * metres < overlap);
                if !reached && let Some(c) = grid.cell_at(i) {
                    part.set(c, OCCUPIED);
                }
            }
            part
        })
        .collect()
}

/// Each cell's robot (none where no robot can go): the nearest by
/// `distances` less its weight, the weights tuned over [`ROUNDS`] so that
/// the robots' cell counts meet.
fn balanced_owners(distances: &[Vec<f64>], robots: usize) -> Vec<Option<usize>> {
    let cells = distances.first().map_or(0, Vec::len);
    let mut weight = vec![0.0; robots];
    let mut owner = vec![None; cells];
    for round in 0..=ROUNDS {
        let mut count = vec![0usize; robots];
        for (i, o) in owner.iter_mut().enumerate() {
            *o = (0..robots)
                .filter(|&r| distances[r][i].is_finite())
                .min_by(|&a, &b| {
                    (distances[a][i] - weight[a]).total_cmp(&(distances[b][i] - weight[b]))
                });
            if let Some(r) = *o {
                count[r] += 1;
            }
        }
        if round == ROUNDS {
            break;
        }
        let mean = count.iter().sum::<usize>() as f64 / robots.max(1) as f64;
        for (w, &n) in weight.iter_mut().zip(&count) {
            *w += GAIN * (mean - n as f64) / mean.max(1.0);
        }
    }
    owner
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An open `w` × `h` m grid at 0.05 m with its corner at the origin.
    fn open(w: f64, h: f64) -> OccupancyGrid {
        let res = 0.05;
        let (nx, ny) = ((w / res).round() as usize, (h / res).round() as usize);
        OccupancyGrid::new(nx, ny, res, 0.0, 0.0, 0).unwrap()
    }

    fn free(g: &OccupancyGrid) -> Vec<(f64, f64)> {
        (0..g.len())
            .filter_map(|i| g.cell_at(i))
            .filter(|&c| g.is_traversable(c))
            .map(|c| g.cell_center(c))
            .collect()
    }

    #[test]
    fn an_open_floor_is_shared_evenly_and_the_parts_overlap() {
        let g = open(4.0, 2.0);
        // Starts off centre: the weights still even the parts out.
        let touching = partition(&g, &[(0.5, 1.0), (1.5, 1.0)], 0.0);
        let (a, b) = (free(&touching[0]), free(&touching[1]));
        let (na, nb) = (a.len() as f64, b.len() as f64);
        assert!((na - nb).abs() / (na + nb) < 0.03, "{na} against {nb}");
        // Touching, the parts share out every free cell once.
        assert_eq!(a.len() + b.len(), free(&g).len());
        assert!(a.iter().all(|p| !b.contains(p)));
        // Overlapping by 0.3 m, each reaches about 0.3 m into the other
        // along the straight edge between two starts placed evenly: 5 or 6
        // columns of 40 cells either side.
        let over = partition(&g, &[(1.0, 1.0), (3.0, 1.0)], 0.3);
        let theirs = free(&over[1]);
        let shared = free(&over[0]).iter().filter(|p| theirs.contains(p)).count();
        assert!(
            (2 * 5 * 40..=2 * 6 * 40).contains(&shared),
            "{shared} shared"
        );
    }

    #[test]
    fn a_part_is_reached_through_its_own_cells_only() {
        // Two rooms, a door in the wall between them at the top; the robot
        // starting in the left room keeps its room, the door and beyond
        // go by the balance, and each part is in one piece.
        let mut g = open(4.0, 2.0);
        for i in 0..g.len() {
            let c = g.cell_at(i).unwrap();
            let (x, y) = g.cell_center(c);
            if (x - 2.0).abs() < 0.1 && y < 1.5 {
                g.set(c, OCCUPIED);
            }
        }
        let parts = partition(&g, &[(0.5, 0.5), (3.5, 0.5)], 0.3);
        for (k, part) in parts.iter().enumerate() {
            let cells = free(part);
            let start = part.world_to_cell(cells[0].0, cells[0].1).unwrap();
            let reach = ticks_to_nearest(part, &[start]);
            let connected = cells.iter().all(|&(x, y)| {
                let c = part.world_to_cell(x, y).unwrap();
                reach[part.index(c).unwrap()] != u32::MAX
            });
            assert!(connected, "part {k} is in pieces");
        }
    }
}
