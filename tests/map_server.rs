//! ROS map_server maps: loading the hand-made map in tests/data/maps, clear
//! errors for bad yaml files, save→load round trips and merged rectangles.

use std::path::{Path, PathBuf};

use navtwin::base::error::Error;
use navtwin::base::pose::Pose2;
use navtwin::world::map_server::{self, MapServerMap};

const U: i8 = -1;
const F: i8 = 0;
const O: i8 = 100;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/maps")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("map_server_tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn hand_made_map_loads_with_the_right_cells() {
    let m = map_server::load(&data("small.yaml")).unwrap();
    assert_eq!((m.width, m.height), (5, 4));
    assert_eq!(m.resolution, 0.5);
    assert_eq!(m.origin, Pose2::new(-1.0, -0.5, 0.0));
    // Row 0 is the bottom image row; 128 is unknown, 230 free, 80 occupied.
    #[rustfmt::skip]
    let want = vec![
        O, O, F, O, O,
        O, F, F, F, O,
        O, F, U, F, O,
        O, O, O, O, O,
    ];
    assert_eq!(m.cells, want);
    // The bottom-left cell's centre is a quarter metre in from the origin.
    assert_eq!(m.cell_center(0, 0), (-0.75, -0.25));
    assert_eq!(m.cell_at(0.1, 0.1), Some((2, 1)));
    assert_eq!(m.cell_at(-1.1, 0.0), None);
    let e = m.extent();
    assert_eq!((e.min_x, e.min_y, e.max_x, e.max_y), (-1.0, -0.5, 1.5, 1.5));
}

#[test]
fn negate_swaps_black_and_white() {
    let m = map_server::load(&data("small_negate.yaml")).unwrap();
    // p = v / 255: 0 free, 254 and 230 occupied, 128 and 80 unknown.
    #[rustfmt::skip]
    let want = vec![
        F, F, O, F, F,
        F, O, O, O, F,
        F, O, U, O, U,
        F, F, F, F, F,
    ];
    assert_eq!(m.cells, want);
}

fn load_err(name: &str) -> (String, String) {
    match map_server::load(&data(name)) {
        Err(Error::Invalid {
            path,
            field,
            message,
        }) => {
            assert_eq!(path, data(name), "the error names the yaml");
            (field, message)
        }
        other => panic!("{name}: expected an Invalid error, got {other:?}"),
    }
}

#[test]
fn missing_resolution_is_a_clear_error() {
    let (field, message) = load_err("bad_no_resolution.yaml");
    assert_eq!(field, "resolution");
    assert!(message.contains("missing"), "{message}");
}

#[test]
fn non_positive_resolution_is_a_clear_error() {
    let (field, message) = load_err("bad_zero_resolution.yaml");
    assert_eq!(field, "resolution");
    assert!(message.contains("≥ 0.001 m"), "{message}");
}

#[test]
fn bad_thresholds_are_a_clear_error() {
    let (field, message) = load_err("bad_thresholds.yaml");
    assert_eq!(field, "free_thresh");
    assert!(message.contains("below occupied_thresh"), "{message}");
    let (field, message) = load_err("bad_threshold_range.yaml");
    assert_eq!(field, "occupied_thresh");
    assert!(message.contains("a probability; range 0 … 1"), "{message}");
}

#[test]
fn missing_image_is_a_clear_error() {
    let (field, message) = load_err("bad_missing_image.yaml");
    assert_eq!(field, "image");
    assert!(message.contains("no_such_map.pgm"), "{message}");
}

#[test]
fn modes_other_than_trinary_are_refused() {
    let (field, message) = load_err("bad_mode.yaml");
    assert_eq!(field, "mode");
    assert!(
        message.contains("scale") && message.contains("trinary"),
        "{message}"
    );
}

#[test]
fn missing_yaml_is_an_io_error_naming_it() {
    let err = map_server::load(&data("nope.yaml")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(err.to_string().contains("nope.yaml"));
}

#[test]
fn colour_png_uses_the_channel_mean() {
    // Red: mean 85, p = 170/255 = 0.667 > 0.65, occupied. Cyan: mean 170,
    // p = 0.333, unknown. White: free. Written with the image crate here.
    let png = scratch("colour.png");
    let img = image::RgbImage::from_fn(3, 1, |x, _| match x {
        0 => image::Rgb([255, 0, 0]),
        1 => image::Rgb([0, 255, 255]),
        _ => image::Rgb([255, 255, 255]),
    });
    img.save(&png).unwrap();
    let yaml = scratch("colour.yaml");
    std::fs::write(
        &yaml,
        "image: colour.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let m = map_server::load(&yaml).unwrap();
    assert_eq!(m.cells, vec![O, U, F]);
}

/// A 40 × 30 map with border walls, an inner wall with a door, and a few
/// scattered occupied and unknown cells.
fn walled_map(origin: Pose2) -> MapServerMap {
    let (w, h) = (40, 30);
    let mut cells = vec![F; w * h];
    for r in 0..h {
        for c in 0..w {
            let border = r == 0 || c == 0 || r == h - 1 || c == w - 1;
            let inner = c == 20 && !(12..16).contains(&r);
            let speck = [(5, 5), (6, 5), (30, 22), (10, 25)].contains(&(c, r));
            if border || inner || speck {
                cells[r * w + c] = O;
            } else if (r * 5 + c) % 31 == 0 {
                cells[r * w + c] = U;
            }
        }
    }
    MapServerMap {
        resolution: 0.05,
        origin,
        width: w,
        height: h,
        cells,
    }
}

#[test]
fn save_then_load_gives_the_same_map() {
    let map = walled_map(Pose2::new(1.5, -2.25, 0.3));
    let yaml = scratch("round_trip.yaml");
    map_server::save(&map, &yaml).unwrap();
    let pgm = std::fs::read(yaml.with_extension("pgm")).unwrap();
    assert!(pgm.starts_with(b"P5\n"));
    let back = map_server::load(&yaml).unwrap();
    assert_eq!(back, map);
    // No temporary files are left behind.
    let partial = std::fs::read_dir(yaml.parent().unwrap())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .map(|e| e.file_name().to_string_lossy().ends_with(".partial"))
                .unwrap_or(false)
        })
        .count();
    assert_eq!(partial, 0);
}

#[test]
fn save_refuses_a_map_of_the_wrong_size() {
    let mut map = walled_map(Pose2::default());
    map.cells.pop();
    let err = map_server::save(&map, &scratch("short.yaml")).unwrap_err();
    assert!(err.to_string().contains("cells"), "{err}");
}

#[test]
fn merged_rectangles_cover_exactly_the_occupied_cells() {
    for origin in [Pose2::new(0.0, 0.0, 0.0), Pose2::new(1.0, 2.0, 0.5)] {
        let map = walled_map(origin);
        let rects = map_server::occupied_rects(&map);
        let mut occupied = 0;
        for r in 0..map.height {
            for c in 0..map.width {
                let (x, y) = map.cell_center(c, r);
                let covering = rects.iter().filter(|q| q.contains(x, y)).count();
                let want = usize::from(map.get(c, r) == Some(O));
                assert_eq!(covering, want, "cell ({c}, {r}) at ({x:.3}, {y:.3})");
                occupied += want;
            }
        }
        // Greedy from the bottom: the bottom row, both side columns, two inner
        // wall pieces (the upper one takes its top-row cell, splitting the top
        // row in two) and 3 specks (one a pair): 10 rectangles for 164 cells.
        assert_eq!(occupied, 164);
        assert_eq!(rects.len(), 10);
        assert!(rects.iter().all(|q| q.yaw == origin.yaw));
    }
}

#[test]
fn one_full_block_is_one_rectangle() {
    let map = MapServerMap {
        resolution: 0.1,
        origin: Pose2::new(-1.0, 0.0, 0.0),
        width: 3,
        height: 2,
        cells: vec![O; 6],
    };
    let rects = map_server::occupied_rects(&map);
    assert_eq!(rects.len(), 1);
    let r = rects[0];
    assert!((r.cx + 0.85).abs() < 1e-12 && (r.cy - 0.1).abs() < 1e-12);
    assert!((r.half_x - 0.15).abs() < 1e-12 && (r.half_y - 0.1).abs() < 1e-12);
}
