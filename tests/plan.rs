//! Path planning: known optimal lengths, agreement between planners,
//! admissibility, corners, inflation, errors and determinism.

use navtwin::base::shapes::{Bounds, Rect, Shape};
use navtwin::services::plan::{
    Algorithm, Connectivity, GridGraph, Heuristic, PlanError, Planner, PlannerWorkspace,
};
use navtwin::world::grid::{Cell, FREE, INFLATED, OCCUPIED, OccupancyGrid, UNKNOWN};
use navtwin::world::raster::{self, inflate, rasterize};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SQRT2: f64 = std::f64::consts::SQRT_2;

/// A grid drawn as text, top row first: `#` occupied, `?` unknown, `S`/`G`
/// start and goal (free), anything else free. Resolution 0.1 m.
fn ascii(rows: &[&str]) -> (OccupancyGrid, Cell, Cell) {
    let h = rows.len();
    let w = rows[0].len();
    let mut cells = vec![FREE; w * h];
    let (mut s, mut g) = (Cell::default(), Cell::default());
    for (r, line) in rows.iter().enumerate() {
        let y = h - 1 - r;
        for (x, ch) in line.chars().enumerate() {
            match ch {
                '#' => cells[y * w + x] = OCCUPIED,
                '?' => cells[y * w + x] = UNKNOWN,
                'S' => s = Cell::new(x, y),
                'G' => g = Cell::new(x, y),
                _ => {}
            }
        }
    }
    let grid = OccupancyGrid::from_cells(w, h, 0.1, 0.0, 0.0, cells).unwrap();
    (grid, s, g)
}

fn random_grid(seed: u64, w: usize, h: usize, p: f64) -> (OccupancyGrid, Cell, Cell) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cells: Vec<i8> = (0..w * h)
        .map(|_| if rng.random_bool(p) { OCCUPIED } else { FREE })
        .collect();
    let grid = OccupancyGrid::from_cells(w, h, 0.05, 0.0, 0.0, cells).unwrap();
    let free: Vec<Cell> = (0..grid.len())
        .filter_map(|i| grid.cell_at(i))
        .filter(|&c| grid.is_traversable(c))
        .collect();
    let s = free[rng.random_range(0..free.len())];
    let g = free[rng.random_range(0..free.len())];
    (grid, s, g)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn every_algorithm_finds_the_known_optimal_length() {
    let empty = OccupancyGrid::new(10, 10, 0.1, 0.0, 0.0, FREE).unwrap();
    let gap = ascii(&[
        "...G...", // the gap is the top cell of column 3
        "...#...", //
        "...#...", //
        "...#...", //
        "S..#..E", //
    ]);
    let gap_goal = Cell::new(6, 0);
    let u = ascii(&[
        "#########",
        "#S.....##",
        "######.##",
        "#G.....##",
        "#########",
    ]);
    // (grid, start, goal, 4-connected length, 8-connected length), in cells.
    let cases = [
        (
            empty.clone(),
            Cell::new(0, 0),
            Cell::new(9, 9),
            18.0,
            9.0 * SQRT2,
        ),
        (
            empty,
            Cell::new(2, 7),
            Cell::new(8, 3),
            10.0,
            4.0 * SQRT2 + 2.0,
        ),
        // Up to the gap, through it (no diagonal past the wall's end), down.
        (gap.0.clone(), gap.1, gap_goal, 14.0, 4.0 * SQRT2 + 6.0),
        // A one-cell U-turn corridor: no diagonal may cut its bends.
        (u.0.clone(), u.1, u.2, 12.0, 12.0),
    ];
    for (grid, s, g, four, eight) in cases {
        for (conn, want) in [(Connectivity::Four, four), (Connectivity::Eight, eight)] {
            let mut planner = Planner::new(&grid, conn);
            for &algo in Algorithm::for_connectivity(conn) {
                let plan = planner.plan(algo, s, g).unwrap();
                assert!(
                    close(plan.length_cells, want),
                    "{algo} {conn}-connected {s}→{g}: {} ≠ {want}",
                    plan.length_cells
                );
                assert!(close(plan.length_m, want * 0.1));
                assert_eq!(plan.cells.first(), Some(&s));
                assert_eq!(plan.cells.last(), Some(&g));
                for pair in plan.cells.windows(2) {
                    let (dx, dy) = (pair[1].x.abs_diff(pair[0].x), pair[1].y.abs_diff(pair[0].y));
                    assert!(dx <= 1 && dy <= 1 && dx + dy >= 1);
                    assert!(conn == Connectivity::Eight || dx + dy == 1);
                    assert!(grid.is_traversable(pair[1]));
                }
            }
        }
    }
}

#[test]
fn diagonal_moves_never_cut_a_blocked_corner() {
    let (grid, s, g) = ascii(&[".G", "S#"]);
    let plan = navtwin::services::plan::plan(&grid, Algorithm::Dijkstra, Connectivity::Eight, s, g)
        .unwrap();
    assert!(close(plan.length_cells, 2.0), "{}", plan.length_cells);
    let (grid, s, g) = ascii(&["#G", "S#"]);
    let err = navtwin::services::plan::plan(&grid, Algorithm::Dijkstra, Connectivity::Eight, s, g)
        .unwrap_err();
    assert!(
        matches!(err, PlanError::NoPath { expanded: 1, .. }),
        "{err}"
    );
}

#[test]
fn four_connected_planners_agree_on_random_grids() {
    let mut found = 0;
    for seed in 0..250u64 {
        let (grid, s, g) = random_grid(seed, 40, 30, 0.3);
        let mut planner = Planner::new(&grid, Connectivity::Four);
        let results: Vec<_> = Algorithm::THESIS
            .iter()
            .map(|&a| planner.plan(a, s, g))
            .collect();
        match &results[1] {
            Ok(dijkstra) => {
                found += 1;
                for r in &results {
                    let p = r.as_ref().unwrap();
                    assert!(
                        close(p.length_cells, dijkstra.length_cells),
                        "seed {seed}: {} {} ≠ dijkstra {}",
                        p.algorithm,
                        p.length_cells,
                        dijkstra.length_cells
                    );
                }
                for astar in &results[2..] {
                    let a = astar.as_ref().unwrap();
                    assert!(
                        a.expanded <= dijkstra.expanded,
                        "seed {seed}: {} expanded {} > dijkstra {}",
                        a.algorithm,
                        a.expanded,
                        dijkstra.expanded
                    );
                }
            }
            Err(PlanError::NoPath { .. }) => {
                assert!(
                    results
                        .iter()
                        .all(|r| matches!(r, Err(PlanError::NoPath { .. })))
                );
            }
            Err(e) => panic!("seed {seed}: {e}"),
        }
    }
    assert!(found > 100, "only {found} connected pairs");
}

#[test]
fn eight_connected_planners_agree_on_random_grids() {
    for seed in 0..200u64 {
        let (grid, s, g) = random_grid(seed, 35, 35, 0.3);
        let mut planner = Planner::new(&grid, Connectivity::Eight);
        let results: Vec<_> = Algorithm::for_connectivity(Connectivity::Eight)
            .iter()
            .map(|&a| planner.plan(a, s, g).map(|p| (p.length_cells, p.expanded)))
            .collect();
        if let Ok((len, expanded)) = results[0] {
            for r in &results[1..] {
                let (l, e) = r.as_ref().unwrap();
                assert!(close(*l, len), "seed {seed}: {l} ≠ {len}");
                assert!(*e <= expanded, "seed {seed}: A* {e} > dijkstra {expanded}");
            }
        }
    }
}

#[test]
fn heuristics_never_exceed_the_true_remaining_cost() {
    for seed in 0..20u64 {
        let (grid, _, goal) = random_grid(1000 + seed, 18, 14, 0.25);
        for (conn, heuristics) in [
            (
                Connectivity::Four,
                &[
                    Heuristic::Manhattan,
                    Heuristic::Euclidean,
                    Heuristic::Octile,
                ][..],
            ),
            (
                Connectivity::Eight,
                &[Heuristic::Euclidean, Heuristic::Octile][..],
            ),
        ] {
            let mut planner = Planner::new(&grid, conn);
            for i in 0..grid.len() {
                let c = grid.cell_at(i).unwrap();
                let Ok(truth) = planner.plan(Algorithm::Dijkstra, c, goal) else {
                    continue;
                };
                for &h in heuristics {
                    let est = h.estimate(conn, c, goal);
                    assert!(
                        est <= truth.length_cells + 1e-9,
                        "{h:?} {conn}: {c}→{goal} estimate {est} > {}",
                        truth.length_cells
                    );
                }
            }
        }
    }
}

#[test]
fn l_shaped_path_has_two_ends_and_the_bend_as_corners() {
    let (grid, s, g) = ascii(&[
        "##########",
        "######G###",
        "######.###",
        "######.###",
        "######.###",
        "S......###",
    ]);
    let bend = Cell::new(6, 0);
    for &algo in &Algorithm::ALL {
        let plan = navtwin::services::plan::plan(&grid, algo, Connectivity::Four, s, g).unwrap();
        assert_eq!(plan.corners(), vec![s, bend, g], "{algo}");
        let pts = plan.corner_points();
        assert_eq!(
            pts,
            vec![
                grid.cell_center(s),
                grid.cell_center(bend),
                grid.cell_center(g)
            ]
        );
    }
}

fn apartment() -> (Bounds, Vec<Shape>) {
    let b = Bounds {
        min_x: 0.0,
        min_y: 0.0,
        max_x: 5.8,
        max_y: 5.1,
    };
    let rect = |cx, cy, hx, hy, yaw| {
        Shape::Rect(Rect {
            cx,
            cy,
            half_x: hx,
            half_y: hy,
            yaw,
        })
    };
    let shapes = vec![
        rect(2.9, 0.05, 2.9, 0.05, 0.0),
        rect(2.9, 5.05, 2.9, 0.05, 0.0),
        rect(0.05, 2.55, 0.05, 2.55, 0.0),
        rect(5.75, 2.55, 0.05, 2.55, 0.0),
        rect(2.4, 1.6, 0.05, 1.5, 0.0),
        rect(4.2, 3.3, 1.5, 0.05, 0.0),
        rect(1.0, 4.2, 0.4, 0.3, 0.3),
        Shape::Circle {
            cx: 4.3,
            cy: 1.5,
            radius: 0.35,
        },
        Shape::Polygon(vec![(0.6, 1.0), (1.3, 0.9), (1.1, 1.6)]),
    ];
    (b, shapes)
}

#[test]
fn inflation_keeps_every_path_cell_the_radius_from_obstacles() {
    let (bounds, shapes) = apartment();
    let raw = rasterize(&bounds, &shapes, 0.05).unwrap();
    let radius = 0.2;
    let grid = inflate(&raw, radius).unwrap();
    assert!(grid.cells().contains(&INFLATED));
    let (start, goal) = ((0.5, 0.5), (5.2, 4.6));
    for conn in [Connectivity::Four, Connectivity::Eight] {
        let mut planner = Planner::new(&grid, conn);
        for &algo in Algorithm::for_connectivity(conn) {
            let plan = planner.plan_points(algo, start, goal).unwrap();
            for &(x, y) in &plan.points {
                for shape in &shapes {
                    let d = raster::distance_to_shape(x, y, shape);
                    assert!(
                        d >= radius,
                        "{algo}: ({x:.3}, {y:.3}) is {d:.4} m from {shape:?}"
                    );
                }
            }
        }
    }
    // Without inflation the same plan passes closer than the radius.
    let plan = Planner::new(&raw, Connectivity::Four)
        .plan_points(Algorithm::Dijkstra, start, goal)
        .unwrap();
    let closest = plan
        .points
        .iter()
        .flat_map(|&(x, y)| {
            shapes
                .iter()
                .map(move |s| raster::distance_to_shape(x, y, s))
        })
        .fold(f64::INFINITY, f64::min);
    assert!(closest < radius, "{closest}");
}

#[test]
fn endpoints_outside_the_map_are_named() {
    let (grid, s, g) = ascii(&["S...", "...G"]);
    let mut planner = Planner::new(&grid, Connectivity::Four);
    let e = planner
        .plan(Algorithm::Bfs, Cell::new(4, 0), g)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "start cell (4, 0) is outside the 4 × 2 cell map"
    );
    let e = planner
        .plan_points(Algorithm::Dijkstra, (0.05, 0.05), (0.35, 0.25))
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "goal (0.350, 0.250) m is outside the map (x 0.000 … 0.400 m, y 0.000 … 0.200 m)"
    );
    let e = planner
        .plan_points(Algorithm::Dijkstra, (f64::NAN, 0.0), (0.35, 0.05))
        .unwrap_err();
    assert!(matches!(e, PlanError::PointOutside { .. }), "{e}");
    assert!(planner.plan(Algorithm::Bfs, s, g).is_ok());
}

#[test]
fn blocked_endpoints_name_the_nearest_free_cell() {
    let (mut grid, s, _) = ascii(&["S..##", "...##"]);
    grid.set(Cell::new(2, 0), UNKNOWN);
    let inflated = {
        let mut g = grid.clone();
        g.set(Cell::new(0, 0), INFLATED);
        g
    };
    let mut planner = Planner::new(&grid, Connectivity::Four);
    let e = planner
        .plan(Algorithm::AStar(Heuristic::Manhattan), s, Cell::new(4, 0))
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "goal cell (4, 0) at (0.450, 0.050) m is occupied; the nearest free cell is (2, 1) at (0.250, 0.150) m"
    );
    let e = planner
        .plan(Algorithm::Bfs, Cell::new(2, 0), s)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "start cell (2, 0) at (0.250, 0.050) m is unknown; the nearest free cell is (1, 0) at (0.150, 0.050) m"
    );
    let e = Planner::new(&inflated, Connectivity::Four)
        .plan(Algorithm::Dijkstra, Cell::new(0, 0), s)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "start cell (0, 0) at (0.050, 0.050) m is inflated (too close to an obstacle); the nearest free cell is (1, 0) at (0.150, 0.050) m"
    );
    let full = OccupancyGrid::new(2, 2, 0.1, 0.0, 0.0, OCCUPIED).unwrap();
    let e = navtwin::services::plan::plan(
        &full,
        Algorithm::Bfs,
        Connectivity::Four,
        Cell::new(0, 0),
        Cell::new(1, 1),
    )
    .unwrap_err();
    assert!(e.to_string().ends_with("; the map has no free cell"), "{e}");
}

#[test]
fn no_path_reports_the_cells_explored() {
    // The start's region has 5 cells; the goal is walled off.
    let (grid, s, g) = ascii(&["S.#..", "..#.G", "#.#.."]);
    for &algo in &Algorithm::THESIS {
        let e = navtwin::services::plan::plan(&grid, algo, Connectivity::Four, s, g).unwrap_err();
        assert_eq!(
            e,
            PlanError::NoPath {
                start: s,
                goal: g,
                expanded: 5
            }
        );
        assert_eq!(
            e.to_string(),
            "no path from cell (0, 2) to cell (4, 1): explored 5 cells"
        );
    }
}

#[test]
fn unsuitable_algorithms_and_names_are_refused() {
    let (grid, s, g) = ascii(&["S..", "..G"]);
    let mut planner = Planner::new(&grid, Connectivity::Eight);
    let e = planner.plan(Algorithm::Bfs, s, g).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bfs is not optimal on a 8-connected grid; use one of: dijkstra, astar-euclid, astar-octile"
    );
    assert!(
        planner
            .plan(Algorithm::AStar(Heuristic::Manhattan), s, g)
            .is_err()
    );
    for a in Algorithm::ALL {
        assert_eq!(a.name().parse::<Algorithm>().unwrap(), a);
    }
    let e = "astar".parse::<Algorithm>().unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown algorithm 'astar': expected one of bfs, dijkstra, astar-euclid, astar-manhattan, astar-octile"
    );
    assert_eq!("8".parse::<Connectivity>().unwrap(), Connectivity::Eight);
    assert!("6".parse::<Connectivity>().is_err());
}

#[test]
fn plans_are_deterministic_and_workspace_reuse_changes_nothing() {
    let (grid, s, g) = random_grid(7, 120, 90, 0.25);
    let graph = GridGraph::new(&grid, Connectivity::Four);
    let mut reused = PlannerWorkspace::new();
    for algo in Algorithm::THESIS {
        let Ok(first) = graph.plan(&mut reused, algo, s, g) else {
            panic!("seed 7 should connect");
        };
        let again = graph.plan(&mut reused, algo, s, g).unwrap();
        let fresh = graph
            .plan(&mut PlannerWorkspace::new(), algo, s, g)
            .unwrap();
        for other in [&again, &fresh] {
            assert_eq!(first.cells, other.cells, "{algo}");
            assert_eq!(first.expanded, other.expanded);
            assert_eq!(first.memory, other.memory);
        }
        assert_eq!(reused.expanded_cells(&graph).len(), first.expanded);
    }
}

#[test]
fn memory_is_counted_from_the_search_structures() {
    let (grid, s, g) = random_grid(3, 60, 50, 0.2);
    let padded = 62 * 52;
    let mut planner = Planner::new(&grid, Connectivity::Four);
    let bfs = planner.plan(Algorithm::Bfs, s, g).unwrap();
    assert_eq!(bfs.memory.per_cell_bytes, padded);
    assert_eq!(bfs.memory.frontier_peak_bytes % 4, 0);
    let dij = planner.plan(Algorithm::Dijkstra, s, g).unwrap();
    assert_eq!(dij.memory.per_cell_bytes, padded);
    assert_eq!(dij.memory.frontier_peak_bytes % 4, 0);
    assert!(bfs.memory.frontier_peak_bytes > 0 && dij.memory.frontier_peak_bytes > 0);
    let astar = planner
        .plan(Algorithm::AStar(Heuristic::Euclidean), s, g)
        .unwrap();
    assert_eq!(astar.memory.per_cell_bytes, padded * 2);
    // The frontier can never hold more than the search touched.
    assert!(dij.memory.frontier_peak_bytes <= 4 * 4 * dij.expanded);
    let eight = Planner::new(&grid, Connectivity::Eight)
        .plan(Algorithm::Dijkstra, s, g)
        .unwrap();
    assert_eq!(eight.memory.per_cell_bytes, padded * (1 + 8));
    assert_eq!(eight.memory.frontier_peak_bytes % 16, 0);
}

#[test]
fn rasterised_world_plans_round_the_furniture() {
    let (bounds, shapes) = apartment();
    let grid = rasterize(&bounds, &shapes, 0.05).unwrap();
    assert_eq!((grid.width(), grid.height()), (116, 102));
    let mut planner = Planner::new(&grid, Connectivity::Four);
    let plan = planner
        .plan_points(
            Algorithm::AStar(Heuristic::Euclidean),
            (0.5, 0.5),
            (5.2, 4.6),
        )
        .unwrap();
    let straight = (4.7f64).hypot(4.1);
    assert!(plan.length_m > straight && plan.length_m <= 4.7 + 4.1 + 1.0);
    assert!(plan.time.as_secs_f64() < 1.0);
}

#[test]
fn one_workspace_serves_many_graphs_and_generations() {
    // Two different maps of the same size, alternated for more searches than
    // the workspace has generations: every plan matches a fresh workspace's.
    let a = random_grid(11, 50, 40, 0.25);
    let b = random_grid(12, 50, 40, 0.25);
    let graphs = [
        GridGraph::new(&a.0, Connectivity::Four),
        GridGraph::new(&b.0, Connectivity::Four),
    ];
    let mut ws = PlannerWorkspace::new();
    for round in 0..40 {
        let (graph, (_, s, g)) = (&graphs[round % 2], if round % 2 == 0 { &a } else { &b });
        let algo = Algorithm::THESIS[round % 4];
        let reused = graph.plan(&mut ws, algo, *s, *g);
        let fresh = graph.plan(&mut PlannerWorkspace::new(), algo, *s, *g);
        match (reused, fresh) {
            (Ok(r), Ok(f)) => {
                assert_eq!(
                    (&r.cells, r.expanded),
                    (&f.cells, f.expanded),
                    "round {round}"
                );
                assert_eq!(ws.expanded_cells(graph).len(), r.expanded);
                assert!(ws.expanded_cells(&graphs[1 - round % 2]).is_empty());
            }
            (r, f) => assert_eq!(r.is_err(), f.is_err(), "round {round}"),
        }
    }
}
