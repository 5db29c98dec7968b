//! The synthetic magnetic field against hand-computed values and the laws it
//! must obey (curl-free and divergence-free away from sources).

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use navtwin::base::shapes::Bounds;
use navtwin::sim::field::spec::{BarSpec, CurrentSpec, DipoleSpec, EarthSpec, FieldSpec};
use navtwin::sim::field::{Bar, Dipole, LineCurrent, MagneticField};

/// The world's box the field is built for (only presets use it).
const BOX: Bounds = Bounds {
    min_x: -2.0,
    min_y: -2.0,
    max_x: 2.0,
    max_y: 2.0,
};

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn assert_close(got: Vector3<f64>, want: Vector3<f64>, tol: f64) {
    assert!(
        (got - want).norm() <= tol,
        "got {got:?}, want {want:?} (tolerance {tol:e})"
    );
}

fn sources_only() -> MagneticField {
    MagneticField::earth_only(Vector3::zeros())
}

#[test]
fn dipole_matches_closed_form_on_axis_equator_and_off_axis() {
    let mut f = sources_only();
    f.dipoles.push(Dipole {
        position: v(0.0, 0.0, 0.0),
        moment: v(0.0, 0.0, 1.0),
    });
    // On axis, r = 0.5 m: 2 · μ0/4π · m / r³ = 2e-7 / 0.125 = 1.6 µT along +z.
    assert_close(f.at(v(0.0, 0.0, 0.5)), v(0.0, 0.0, 1.6e-6), 1e-15);
    // On the equator: −μ0/4π · m / r³ = −0.8 µT.
    assert_close(f.at(v(0.5, 0.0, 0.0)), v(0.0, 0.0, -0.8e-6), 1e-15);
    // r = (0.3, 0, 0.4): r̂ = (0.6, 0, 0.8), m·r̂ = 0.8,
    // 3 r̂ (m·r̂) − m = (1.44, 0, 0.92), times 1e-7 / 0.125.
    assert_close(f.at(v(0.3, 0.0, 0.4)), v(1.152e-6, 0.0, 0.736e-6), 1e-15);
    // Shifted dipole, moment along x, on its axis 0.2 m away: 2e-7 · 3 / 0.008 = 75 µT.
    f.dipoles[0] = Dipole {
        position: v(1.0, 2.0, -0.1),
        moment: v(3.0, 0.0, 0.0),
    };
    assert_close(f.at(v(1.2, 2.0, -0.1)), v(75e-6, 0.0, 0.0), 1e-13);
}

#[test]
fn line_current_matches_biot_savart() {
    let mut f = sources_only();
    // A wire along +z through (1, 0, 0) with 5 A; at 0.25 m in +y:
    // μ0 I / (2π d) = 2e-7 · 5 / 0.25 = 4 µT, direction ẑ × ŷ = −x̂.
    f.currents.push(LineCurrent {
        point: v(1.0, 0.0, 0.0),
        direction: v(0.0, 0.0, 2.0),
        current_a: 5.0,
    });
    assert_close(f.at(v(1.0, 0.25, 0.7)), v(-4e-6, 0.0, 0.0), 1e-15);
    // A cable along x under the floor, 10 A, seen 0.4 m above it:
    // 2e-7 · 10 / 0.4 = 5 µT, direction x̂ × ẑ = −ŷ.
    f.currents[0] = LineCurrent {
        point: v(0.0, 1.0, -0.2),
        direction: v(1.0, 0.0, 0.0),
        current_a: 10.0,
    };
    assert_close(f.at(v(3.0, 1.0, 0.2)), v(0.0, -5e-6, 0.0), 1e-15);
}

#[test]
fn earth_default_is_eindhoven_2026_in_enu() {
    // facts §8.1, ENU at 2026.0: (0.954, 19.419, −45.339) µT.
    let b = MagneticField::default().at(v(1.0, -2.0, 0.2)) * 1e6;
    assert_close(b, v(0.954, 19.419, -45.339), 0.01);
    assert!((b.norm() - 49.331).abs() < 1e-9);
    // Inclination from the vector: atan(down / horizontal) = 66.79°.
    let inc = (-b.z).atan2(b.x.hypot(b.y)).to_degrees();
    assert!((inc - 66.79).abs() < 1e-9);
}

#[test]
fn earth_turns_with_map_north() {
    // Geographic north along map +x: east is then map −y.
    let spec = EarthSpec {
        map_north_deg: 0.0,
        ..EarthSpec::default()
    };
    assert_close(spec.vector() * 1e6, v(19.419, -0.954, -45.339), 0.01);
    // No declination, north along +y: the field has no x component.
    let spec = EarthSpec {
        declination_deg: 0.0,
        ..EarthSpec::default()
    };
    assert!(spec.vector().x.abs() < 1e-20 && spec.vector().y > 0.0);
}

/// The field of a bar as a dense sum of point dipoles (midpoint rule).
fn bar_by_dipole_sum(bar: &Bar, p: Vector3<f64>, n: usize) -> Vector3<f64> {
    let len = (bar.to - bar.from).norm();
    let step = (bar.to - bar.from) / n as f64;
    let mut f = sources_only();
    f.dipoles = (0..n)
        .map(|i| Dipole {
            position: bar.from + step * (i as f64 + 0.5),
            moment: bar.moment_per_m * (len / n as f64),
        })
        .collect();
    f.at(p)
}

#[test]
fn bar_equals_a_dense_line_of_dipoles() {
    let bar = Bar {
        from: v(0.0, 0.0, -0.2),
        to: v(1.5, 0.5, -0.3),
        moment_per_m: v(2.0, -1.0, 3.0),
    };
    let mut f = sources_only();
    f.bars.push(bar);
    let points = [
        v(0.7, 0.25, 0.0),    // above the middle
        v(0.0, 0.0, 0.1),     // above one end
        v(2.0, 0.7, -0.3),    // beyond the other end, near the axis
        v(-0.5, 1.0, 0.3),    // off to the side
        v(0.75, -0.3, -0.25), // beside it, level with it
        v(30.0, -20.0, 10.0), // far away
    ];
    for p in points {
        let exact = f.at(p);
        let sum = bar_by_dipole_sum(&bar, p, 40_000);
        assert!(
            (exact - sum).norm() <= 1e-6 * exact.norm(),
            "at {p:?}: closed form {exact:?}, dipole sum {sum:?}"
        );
    }
    // Far away it is one dipole of moment λ L at the middle.
    let len = (bar.to - bar.from).norm();
    let mut one = sources_only();
    one.dipoles.push(Dipole {
        position: 0.5 * (bar.from + bar.to),
        moment: bar.moment_per_m * len,
    });
    let p = v(40.0, 25.0, -30.0);
    assert!((f.at(p) - one.at(p)).norm() < 1e-3 * one.at(p).norm());
}

/// Jacobian ∂B_i/∂x_j by central differences.
fn jacobian(f: &MagneticField, p: Vector3<f64>, h: f64) -> Matrix3<f64> {
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let mut dp = Vector3::zeros();
        dp[k] = h;
        let d = (f.at(p + dp) - f.at(p - dp)) / (2.0 * h);
        j.set_column(k, &d);
    }
    j
}

fn busy_field() -> MagneticField {
    let spec = FieldSpec {
        earth: EarthSpec::default(),
        dipoles: vec![
            DipoleSpec {
                position: [0.5, 0.5, 0.0],
                moment: [1.0, -2.0, 0.5],
            },
            DipoleSpec {
                position: [-1.0, 1.5, 0.6],
                moment: [0.0, 0.0, 3.0],
            },
        ],
        currents: vec![CurrentSpec {
            point: [0.0, -1.0, -0.1],
            direction: [1.0, 0.3, 0.0],
            current_a: 8.0,
        }],
        bars: vec![BarSpec {
            from: [-1.5, -0.5, -0.2],
            to: [1.5, 0.2, -0.25],
            moment_per_m: [4.0, 1.0, -6.0],
        }],
        ..FieldSpec::default()
    };
    MagneticField::from_spec(&spec, Path::new("test.toml"), &BOX).unwrap()
}

#[test]
fn field_is_curl_free_and_divergence_free_away_from_sources() {
    let f = busy_field();
    let mut checked = 0;
    for ix in -4..=4 {
        for iy in -4..=4 {
            for z in [0.2, 0.35] {
                let p = v(f64::from(ix) * 0.45, f64::from(iy) * 0.45 + 0.1, z);
                let j = jacobian(&f, p, 1e-4);
                let scale = j.norm();
                assert!(scale > 0.0);
                let curl = v(
                    j[(2, 1)] - j[(1, 2)],
                    j[(0, 2)] - j[(2, 0)],
                    j[(1, 0)] - j[(0, 1)],
                );
                let div = j.trace();
                assert!(
                    curl.norm() < 1e-5 * scale,
                    "curl {curl:?} at {p:?}, gradient scale {scale:e}"
                );
                assert!(div.abs() < 1e-5 * scale, "div {div:e} at {p:?}");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 162);
}

#[test]
fn on_a_source_the_field_stays_finite() {
    let f = busy_field();
    for p in [
        v(0.5, 0.5, 0.0),      // on a dipole
        v(0.0, -1.0, -0.1),    // on the wire
        v(-1.5, -0.5, -0.2),   // a bar's end
        v(0.0, -0.15, -0.225), // on the bar
    ] {
        let b = f.at(p);
        assert!(b.iter().all(|c| c.is_finite()), "{b:?} at {p:?}");
    }
}

#[test]
fn bad_sources_are_named() {
    let mut spec = FieldSpec {
        dipoles: vec![
            DipoleSpec {
                position: [0.0; 3],
                moment: [1.0, 0.0, 0.0],
            };
            3
        ],
        ..FieldSpec::default()
    };
    spec.dipoles[2].moment[1] = f64::NAN;
    let err = MagneticField::from_spec(&spec, Path::new("w.toml"), &BOX)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("w.toml: field.dipoles[2].moment:"), "{err}");

    let spec = FieldSpec {
        currents: vec![CurrentSpec {
            point: [0.0; 3],
            direction: [0.0; 3],
            current_a: 1.0,
        }],
        ..FieldSpec::default()
    };
    let err = MagneticField::from_spec(&spec, Path::new("w.toml"), &BOX)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("field.currents[0].direction") && err.contains("zero"),
        "{err}"
    );

    let spec = FieldSpec {
        bars: vec![BarSpec {
            from: [1.0, 2.0, 0.0],
            to: [1.0, 2.0, 0.0],
            moment_per_m: [1.0, 0.0, 0.0],
        }],
        ..FieldSpec::default()
    };
    let err = MagneticField::from_spec(&spec, Path::new("w.toml"), &BOX)
        .unwrap_err()
        .to_string();
    assert!(err.contains("field.bars[0].to"), "{err}");

    let spec = FieldSpec {
        earth: EarthSpec {
            total_ut: f64::INFINITY,
            ..EarthSpec::default()
        },
        ..FieldSpec::default()
    };
    let err = MagneticField::from_spec(&spec, Path::new("w.toml"), &BOX)
        .unwrap_err()
        .to_string();
    assert!(err.contains("field.earth.total_ut"), "{err}");
}

#[test]
fn field_section_parses_from_toml_and_rejects_unknown_keys() {
    let spec: FieldSpec = toml::from_str(
        r#"
        [earth]
        total_ut = 50.0
        [[dipoles]]
        position = [1.0, 2.0, 0.5]
        moment = [0.0, 0.0, 2.0]
        [[bars]]
        from = [0.0, 0.0, -0.2]
        to = [3.0, 0.0, -0.2]
        moment_per_m = [0.0, 5.0, 0.0]
        "#,
    )
    .unwrap();
    assert_eq!(spec.earth.total_ut, 50.0);
    assert_eq!(spec.earth.inclination_deg, 66.79);
    assert_eq!(spec.dipoles.len(), 1);
    assert_eq!(spec.bars.len(), 1);
    let f = MagneticField::from_spec(&spec, Path::new("w.toml"), &BOX).unwrap();
    assert!((f.earth.norm() - 50e-6).abs() < 1e-15);

    let bad = toml::from_str::<FieldSpec>(
        "[[dipoles]]\nposition = [0,0,0]\nmoment = [0,0,1]\nstrength = 2\n",
    );
    assert!(bad.unwrap_err().to_string().contains("strength"));
}
