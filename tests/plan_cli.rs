//! `navtwin plan` and `navtwin map`: goals, the comparison, figures, the
//! study, the map_server export, and errors.

mod common;

use common::{navtwin, root, temp_dir};

use navtwin::services::plan::goal::Goal;
use navtwin::sim::true_world::TrueWorld;
use navtwin::world::grid::Cell;
use navtwin::world::planning_grid::{export, world_grid};
use navtwin::world::raster::rasterize;

fn apartment() -> TrueWorld {
    TrueWorld::load(&root().join("worlds/apartment.toml")).expect("apartment loads")
}

#[test]
fn the_four_planners_agree_from_station_to_every_destination() {
    for to in [
        "door", "table", "sofa", "desk", "window", "shelf", "kitchen", "bed", "plant",
    ] {
        let out = navtwin(&[
            "plan",
            "--world",
            "worlds/apartment.toml",
            "--from",
            "station",
            "--to",
            to,
            "--json",
            "--repeats",
            "1",
        ]);
        assert!(
            out.status.success(),
            "{to}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let rows = rows.as_array().expect("array");
        assert_eq!(rows.len(), 4, "{to}");
        let lengths: Vec<f64> = rows
            .iter()
            .map(|r| r["length_m"].as_f64().expect("length"))
            .collect();
        assert!(
            lengths.iter().all(|l| (l - lengths[0]).abs() < 1e-9),
            "{to}: {lengths:?}"
        );
        let expanded = |i: usize| rows[i]["expanded"].as_u64().expect("expanded");
        assert!(
            expanded(2) <= expanded(1) && expanded(3) <= expanded(1),
            "{to}: A* expands no more than Dijkstra"
        );
        let corners = rows[0]["corner_points"].as_array().expect("corners");
        let last = corners.last().expect("a goal corner");
        let w = apartment();
        let goal = w.landmark(to).expect("landmark");
        assert!((last[0].as_f64().unwrap() - goal.x).abs() <= 0.025 + 1e-9);
        assert!((last[1].as_f64().unwrap() - goal.y).abs() <= 0.025 + 1e-9);
    }
}

#[test]
fn the_table_and_the_figure_are_written() {
    let dir = temp_dir("figure");
    let png = dir.join("plan.png");
    let out = navtwin(&[
        "plan",
        "--world",
        "worlds/apartment.toml",
        "--from",
        "0,0",
        "--to",
        "bed",
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    for name in [
        "bfs",
        "dijkstra",
        "astar-euclid",
        "astar-manhattan",
        "expanded",
        "memory KiB",
    ] {
        assert!(table.contains(name), "{table}");
    }
    let bytes = std::fs::read(&png).expect("figure");
    assert_eq!(&bytes[1..4], b"PNG");
    let image = image::load_from_memory(&bytes).expect("decodes");
    assert!(
        image.width() >= 1000 && image.height() >= 800,
        "two by two panels"
    );
}

#[test]
fn field_goals_are_the_free_extremes_of_the_field() {
    let w = apartment();
    let grid = world_grid(&w, 0.05, 0.24).expect("grid");
    let height = 0.2;
    let magnitude = |(x, y): (f64, f64)| w.field.at(nalgebra::Vector3::new(x, y, height)).norm();
    let max = Goal::MaxField
        .resolve(
            &w,
            &grid,
            height,
            Some(&w.field as &dyn navtwin::services::plan::goal::FieldOracle),
        )
        .expect("max");
    let min = Goal::MinField
        .resolve(
            &w,
            &grid,
            height,
            Some(&w.field as &dyn navtwin::services::plan::goal::FieldOracle),
        )
        .expect("min");
    let cell = grid.world_to_cell(max.0, max.1).expect("on the grid");
    assert!(grid.is_traversable(cell));
    for y in (0..grid.height()).step_by(3) {
        for x in (0..grid.width()).step_by(3) {
            let c = Cell::new(x, y);
            if grid.is_traversable(c) {
                let b = magnitude(grid.cell_center(c));
                assert!(b <= magnitude(max) + 1e-15 && b >= magnitude(min) - 1e-15);
            }
        }
    }
    assert!(magnitude(max) - magnitude(min) > 5e-6, "several µT apart");
}

#[test]
fn bad_requests_fail_with_a_clear_message() {
    let cases: [(&[&str], &str); 6] = [
        (
            &["--from", "station", "--to", "attic"],
            "no landmark \"attic\"",
        ),
        (&["--from", "station", "--to", "9,9"], "outside"),
        (&["--from", "station", "--to", "3.1,1.2"], "nearest"),
        (
            &["--from", "station", "--to", "door", "--algo", "dfs"],
            "unknown algorithm",
        ),
        (
            &["--from", "station", "--to", "door", "--inflation", "-1"],
            "--inflation",
        ),
        (&["--from", "station", "--to", "1,x"], "not a point"),
    ];
    for (args, needle) in cases {
        let mut full = vec!["plan", "--world", "worlds/apartment.toml"];
        full.extend_from_slice(args);
        let out = navtwin(&full);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    // The door of the study room, walled off from the station on a raw grid.
    let out = navtwin(&[
        "plan",
        "--world",
        "worlds/apartment.toml",
        "--from",
        "station",
        "--to",
        "door",
        "--connectivity",
        "8",
        "--algo",
        "bfs",
    ]);
    assert!(!out.status.success());
    let out = navtwin(&[
        "plan",
        "--world",
        "worlds/nowhere.toml",
        "--from",
        "a",
        "--to",
        "b",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("nowhere.toml"));
}

#[test]
fn no_path_is_an_error_naming_the_explored_nodes() {
    let dir = temp_dir("nopath");
    let world = dir.join("split.toml");
    std::fs::write(
        &world,
        "[bounds]\nmin = [0.0, 0.0]\nmax = [4.0, 2.0]\n[start]\nx = 0.5\ny = 1.0\n\
         [[walls]]\nfrom = [2.0, 0.0]\nto = [2.0, 2.0]\n",
    )
    .expect("write world");
    let out = navtwin(&[
        "plan",
        "--world",
        world.to_str().unwrap(),
        "--from",
        "0.5,1",
        "--to",
        "3.5,1",
        "--inflation",
        "0",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("no path") && err.contains("expanded") || err.contains("explored"),
        "{err}"
    );
}

#[test]
fn an_exported_map_loads_back_as_the_same_grid() {
    let dir = temp_dir("export");
    for (file, resolution) in [("apartment.toml", 0.05), ("empty_6x6.toml", 0.1)] {
        let w = TrueWorld::load(&root().join("worlds").join(file)).expect("world");
        let grid = rasterize(&w.bounds, &w.shapes, resolution).expect("grid");
        let yaml = dir.join(format!("{}.yaml", w.name));
        export(&grid, &yaml).expect("export");
        let back = TrueWorld::load(&yaml).expect("the map loads as a world");
        let again = rasterize(&back.bounds, &back.shapes, resolution).expect("grid");
        assert_eq!(again, grid, "{file}");
    }
    let out = navtwin(&[
        "map",
        "worlds/apartment.toml",
        "--out",
        dir.join("cli").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("cli/apartment.yaml").is_file() && dir.join("cli/apartment.pgm").is_file());
}

#[test]
fn the_study_writes_its_tables_and_figures_reproducibly() {
    let dir = temp_dir("study");
    for run in ["a", "b"] {
        let out_dir = dir.join(run);
        let out = navtwin(&[
            "plan",
            "--study",
            "--world",
            "worlds/apartment.toml",
            "--pairs",
            "12",
            "--seed",
            "5",
            "--repeats",
            "1",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let read =
        |run: &str| std::fs::read_to_string(dir.join(run).join("study.csv")).expect("study.csv");
    let a = read("a");
    assert_eq!(a.lines().count(), 1 + 12 * 4);
    // Everything but the wall-clock time column is reproducible.
    let strip = |s: &str| -> Vec<String> {
        s.lines()
            .map(|l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f.remove(11);
                f.join(",")
            })
            .collect()
    };
    assert_eq!(strip(&a), strip(&read("b")));
    let averages = std::fs::read_to_string(dir.join("a/averages.csv")).expect("averages");
    assert_eq!(averages.lines().count(), 5);
    for png in ["expanded.png", "time.png", "memory.png"] {
        assert!(std::fs::metadata(dir.join("a").join(png)).expect(png).len() > 1000);
    }
}
