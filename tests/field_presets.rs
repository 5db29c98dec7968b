//! The generated floor fields against the figures they are meant to match
//! (the anchors from the Aalto robot lab, turtlebot3-facts §8.2 and
//! gp-magnetic.md §4.3), measured on the worlds that use them.

mod common;

use nalgebra::Vector3;
use navtwin::base::noise::NoiseStream;
use navtwin::sim::field::MagneticField;
use navtwin::sim::field::preset::SENSOR_HEIGHT;
use navtwin::sim::true_world::TrueWorld;

/// Statistics of a field over a world's free space at the sensor height.
#[derive(Debug)]
struct FieldStats {
    /// Per-axis standard deviation, µT.
    sigma: [f64; 3],
    /// 1st and 99th percentile of |B|, µT.
    norm_range: (f64, f64),
    /// Distance at which the correlation of |B| deviations falls to 0.5, m.
    half_correlation: f64,
    /// Median vector change per metre over 0.1 m steps, µT/m.
    gradient: f64,
}

fn stats(world: &TrueWorld) -> FieldStats {
    let b = |x: f64, y: f64| world.field.at(Vector3::new(x, y, SENSOR_HEIGHT)) * 1e6;
    let mut rng = NoiseStream::new(5, "field-stats");
    let bounds = world.bounds;
    let mut free = Vec::new();
    while free.len() < 3000 {
        let x = bounds.min_x + rng.uniform() * (bounds.max_x - bounds.min_x);
        let y = bounds.min_y + rng.uniform() * (bounds.max_y - bounds.min_y);
        if world.is_free(x, y) {
            free.push((x, y));
        }
    }
    let fields: Vec<Vector3<f64>> = free.iter().map(|&(x, y)| b(x, y)).collect();
    let n = fields.len() as f64;
    let mean: Vector3<f64> = fields.iter().sum::<Vector3<f64>>() / n;
    let sigma = std::array::from_fn(|c| {
        (fields.iter().map(|f| (f[c] - mean[c]).powi(2)).sum::<f64>() / n).sqrt()
    });
    let mut norms: Vec<f64> = fields.iter().map(|f| f.norm()).collect();
    norms.sort_by(f64::total_cmp);
    let pct = |q: f64| norms[((norms.len() - 1) as f64 * q) as usize];
    let norm_mean = norms.iter().sum::<f64>() / n;
    let norm_var = norms.iter().map(|v| (v - norm_mean).powi(2)).sum::<f64>() / n;
    // Correlation of |B| deviations against separation, in 0.05 m steps.
    let correlation = |r: f64| {
        let mut sum = 0.0;
        let mut count = 0.0;
        for (k, &(x, y)) in free.iter().enumerate() {
            let a = (k as f64 * 2.399_963).sin_cos();
            let (x2, y2) = (x + r * a.1, y + r * a.0);
            if world.is_free(x2, y2) {
                sum += (fields[k].norm() - norm_mean) * (b(x2, y2).norm() - norm_mean);
                count += 1.0;
            }
        }
        sum / count / norm_var
    };
    let mut half_correlation = f64::NAN;
    let mut r = 0.05;
    while r < 4.0 {
        if correlation(r) < 0.5 {
            half_correlation = r;
            break;
        }
        r += 0.05;
    }
    let mut changes: Vec<f64> = free
        .iter()
        .enumerate()
        .map(|(k, &(x, y))| {
            let a = (k as f64 * 1.1).sin_cos();
            (b(x + 0.1 * a.1, y + 0.1 * a.0) - fields[k]).norm() / 0.1
        })
        .collect();
    changes.sort_by(f64::total_cmp);
    FieldStats {
        sigma,
        norm_range: (pct(0.01), pct(0.99)),
        half_correlation,
        gradient: changes[changes.len() / 2],
    }
}

fn world(name: &str) -> TrueWorld {
    TrueWorld::load(&common::root().join("worlds").join(name)).expect("world loads")
}

#[test]
fn the_strong_floor_is_as_strong_and_as_fine_as_a_lab_floor() {
    let s = stats(&world("apartment_strong_floor.toml"));
    eprintln!("strong floor: {s:?}");
    // σ 8–15 µT per axis, |B| correlation 0.5 at 0.2–0.3 m, vector change
    // 30–40 µT/m, |B| 22–85 µT (1st–99th percentile).
    for sigma in s.sigma {
        assert!((7.0..=15.0).contains(&sigma), "{s:?}");
    }
    assert!((0.15..=0.4).contains(&s.half_correlation), "{s:?}");
    assert!((25.0..=50.0).contains(&s.gradient), "{s:?}");
    assert!(s.norm_range.0 > 15.0 && s.norm_range.1 < 95.0, "{s:?}");
}

#[test]
fn the_weak_office_is_weak_and_smooth() {
    let s = stats(&world("apartment_weak_office.toml"));
    eprintln!("weak office: {s:?}");
    for sigma in s.sigma {
        assert!((1.5..=4.5).contains(&sigma), "{s:?}");
    }
    assert!((0.5..=2.5).contains(&s.half_correlation), "{s:?}");
    assert!(s.gradient < 8.0, "{s:?}");
}

#[test]
fn the_apartment_lies_between_them() {
    let strong = stats(&world("apartment_strong_floor.toml"));
    let own = stats(&world("apartment.toml"));
    let weak = stats(&world("apartment_weak_office.toml"));
    eprintln!("apartment: {own:?}");
    let mean = |s: &FieldStats| s.sigma.iter().sum::<f64>() / 3.0;
    assert!(mean(&weak) < mean(&own) && mean(&own) < mean(&strong));
    assert!(weak.gradient < own.gradient && own.gradient < strong.gradient);
}

#[test]
fn a_preset_is_the_same_for_the_same_seed_and_differs_for_another() {
    let a = world("apartment_strong_floor.toml");
    let b = world("apartment_strong_floor.toml");
    assert_eq!(a.field, b.field);
    let mut spec: navtwin::sim::field::spec::FieldSpec =
        toml::from_str("preset = \"strong_floor\"\npreset_seed = 2\n").unwrap();
    let other =
        MagneticField::from_spec(&spec, std::path::Path::new("w.toml"), &a.bounds).expect("builds");
    assert_ne!(a.field, other);
    spec.preset_seed = 1;
    let same =
        MagneticField::from_spec(&spec, std::path::Path::new("w.toml"), &a.bounds).expect("builds");
    assert_eq!(a.field, same);
}

#[test]
fn an_extending_world_keeps_the_base_geometry_and_its_own_name() {
    let base = world("apartment.toml");
    let strong = world("apartment_strong_floor.toml");
    assert_eq!(strong.name, "apartment_strong_floor");
    assert_eq!(strong.shapes.len(), base.shapes.len());
    assert_eq!(strong.landmarks.len(), base.landmarks.len());
    assert!(strong.field.bars.is_empty() && base.field.bars.len() == 6);
    assert!(strong.field.dipoles.len() > 1000);
}
