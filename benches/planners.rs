//! Planner benchmarks: our four planners and the `pathfinding` crate's
//! `bfs`, `dijkstra` and `astar` on the same grids and endpoints, one
//! criterion group per grid. Path costs are checked equal before timing.
//!
//! Grids: (a) the thesis apartment (`worlds/apartment.toml`) at 0.05 m,
//! station → door; (b) 2000 × 2000 cells with seeded random rectangles,
//! corner to corner.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use navtwin::services::plan::graph::STRAIGHT;
use navtwin::services::plan::{Algorithm, Connectivity, GridGraph, Heuristic, PlannerWorkspace};
use navtwin::sim::true_world::TrueWorld;
use navtwin::world::grid::{Cell, FREE, OCCUPIED, OccupancyGrid};
use navtwin::world::raster::rasterize;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The thesis apartment (`worlds/apartment.toml`) rasterised at 0.05 m with
/// no inflation, as the thesis planned; returns the grid, the station cell
/// (the world's start) and the door landmark's cell.
fn apartment() -> (OccupancyGrid, Cell, Cell) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/apartment.toml");
    let world = TrueWorld::load(&path).expect("apartment world loads");
    let grid = rasterize(&world.bounds, &world.shapes, 0.05).expect("apartment rasterises");
    let station = grid
        .world_to_cell(world.start.x, world.start.y)
        .expect("station on the map");
    let door = world.landmark("door").expect("door landmark");
    let door = grid.world_to_cell(door.x, door.y).expect("door on the map");
    (grid, station, door)
}

/// 2000 × 2000 cells with 3000 seeded random rectangles (2–40 cells a side);
/// the corners stay free.
fn random_rectangles() -> (OccupancyGrid, Cell, Cell) {
    let n = 2000;
    let mut cells = vec![FREE; n * n];
    let mut rng = ChaCha8Rng::seed_from_u64(20_240_601);
    for _ in 0..3000 {
        let (w, h) = (rng.random_range(2..=40), rng.random_range(2..=40));
        let (x0, y0) = (rng.random_range(0..n - w), rng.random_range(0..n - h));
        for y in y0..y0 + h {
            cells[y * n + x0..y * n + x0 + w].fill(OCCUPIED);
        }
    }
    for (cx, cy) in [(5, 5), (n - 6, n - 6)] {
        for y in cy - 5..=cy + 5 {
            cells[y * n + cx - 5..=y * n + cx + 5].fill(FREE);
        }
    }
    let grid = OccupancyGrid::from_cells(n, n, 0.05, 0.0, 0.0, cells).expect("valid grid");
    (grid, Cell::new(5, 5), Cell::new(n - 6, n - 6))
}

/// The grid as `pathfinding` sees it: row-major `u32` node ids and a
/// successor function over a padded passability array (no allocation).
struct PfGrid {
    open: Vec<bool>,
    stride: usize,
}

impl PfGrid {
    fn new(grid: &OccupancyGrid) -> Self {
        let stride = grid.width() + 2;
        let mut open = vec![false; stride * (grid.height() + 2)];
        for i in 0..grid.len() {
            let c = grid.cell_at(i).expect("in grid");
            open[(c.y + 1) * stride + c.x + 1] = grid.is_traversable(c);
        }
        PfGrid { open, stride }
    }

    fn id(&self, c: Cell) -> u32 {
        ((c.y + 1) * self.stride + c.x + 1) as u32
    }

    fn cell(&self, id: u32) -> Cell {
        let id = id as usize;
        Cell::new(id % self.stride - 1, id / self.stride - 1)
    }

    fn successors(&self, u: u32) -> impl Iterator<Item = (u32, u64)> + use<> {
        let s = self.stride as isize;
        let mut out = [(0u32, 0u64); 4];
        let mut n = 0;
        for off in [1, s, -1, -s] {
            let v = (u as usize).wrapping_add_signed(off);
            if self.open[v] {
                out[n] = (v as u32, STRAIGHT);
                n += 1;
            }
        }
        out.into_iter().take(n)
    }
}

fn pf_bfs(pf: &PfGrid, s: u32, g: u32) -> Option<Vec<u32>> {
    pathfinding::prelude::bfs(&s, |&u| pf.successors(u).map(|(v, _)| v), |&u| u == g)
}

fn pf_dijkstra(pf: &PfGrid, s: u32, g: u32) -> Option<(Vec<u32>, u64)> {
    pathfinding::prelude::dijkstra(&s, |&u| pf.successors(u), |&u| u == g)
}

fn pf_astar(pf: &PfGrid, s: u32, g: u32, h: Heuristic) -> Option<(Vec<u32>, u64)> {
    let goal = pf.cell(g);
    pathfinding::prelude::astar(
        &s,
        |&u| pf.successors(u),
        |&u| (h.estimate(Connectivity::Four, pf.cell(u), goal) * STRAIGHT as f64) as u64,
        |&u| u == g,
    )
}

/// Plans with every planner once, checks that all costs agree, and prints
/// our metrics (expanded cells, memory) for the record.
fn check_and_report(name: &str, graph: &GridGraph, pf: &PfGrid, s: Cell, g: Cell) {
    let mut ws = PlannerWorkspace::new();
    let mut lengths = Vec::new();
    for algo in Algorithm::THESIS {
        let p = graph
            .plan(&mut ws, algo, s, g)
            .expect("endpoints connected");
        eprintln!(
            "{name} {algo:>16}: length {:.2} m ({} cells), expanded {}, memory {:.1} KiB \
             (per-cell {:.1} + frontier {:.1}), one-shot time {:?}",
            p.length_m,
            p.cells.len(),
            p.expanded,
            p.memory.total_bytes() as f64 / 1024.0,
            p.memory.per_cell_bytes as f64 / 1024.0,
            p.memory.frontier_peak_bytes as f64 / 1024.0,
            p.time
        );
        lengths.push(((p.cells.len() - 1) as u64) * STRAIGHT);
    }
    let (sid, gid) = (pf.id(s), pf.id(g));
    let bfs_len = pf_bfs(pf, sid, gid)
        .expect("pathfinding bfs finds it")
        .len()
        - 1;
    lengths.push(bfs_len as u64 * STRAIGHT);
    lengths.push(pf_dijkstra(pf, sid, gid).expect("dijkstra").1);
    lengths.push(
        pf_astar(pf, sid, gid, Heuristic::Manhattan)
            .expect("astar")
            .1,
    );
    lengths.push(
        pf_astar(pf, sid, gid, Heuristic::Euclidean)
            .expect("astar")
            .1,
    );
    assert!(
        lengths.iter().all(|&l| l == lengths[0]),
        "{name}: path costs differ: {lengths:?}"
    );
}

fn bench_grid(c: &mut Criterion, name: &str, grid: &OccupancyGrid, s: Cell, g: Cell, big: bool) {
    let graph = GridGraph::new(grid, Connectivity::Four);
    let pf = PfGrid::new(grid);
    check_and_report(name, &graph, &pf, s, g);
    let mut group = c.benchmark_group(name);
    if big {
        group
            .sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(8));
    }
    let mut ws = PlannerWorkspace::new();
    for algo in Algorithm::THESIS {
        group.bench_function(algo.name(), |b| {
            b.iter(|| graph.plan(&mut ws, algo, black_box(s), black_box(g)))
        });
    }
    let (sid, gid) = (pf.id(s), pf.id(g));
    group.bench_function("pathfinding-bfs", |b| {
        b.iter(|| pf_bfs(&pf, black_box(sid), gid))
    });
    group.bench_function("pathfinding-dijkstra", |b| {
        b.iter(|| pf_dijkstra(&pf, black_box(sid), gid))
    });
    group.bench_function("pathfinding-astar-euclid", |b| {
        b.iter(|| pf_astar(&pf, black_box(sid), gid, Heuristic::Euclidean))
    });
    group.bench_function("pathfinding-astar-manhattan", |b| {
        b.iter(|| pf_astar(&pf, black_box(sid), gid, Heuristic::Manhattan))
    });
    group.finish();
}

fn planners(c: &mut Criterion) {
    let (grid, s, g) = apartment();
    eprintln!("apartment grid {} × {}", grid.width(), grid.height());
    bench_grid(c, "apartment", &grid, s, g, false);
    let (grid, s, g) = random_rectangles();
    bench_grid(c, "random_2000", &grid, s, g, true);
}

criterion_group!(benches, planners);
criterion_main!(benches);
