//! Magnetic-field GP models: hyperparameter recovery on data from a known
//! GP, analytic likelihood gradients against finite differences, the
//! reduced-rank form against the exact GP, zero curl and unseen-path
//! accuracy of the curl-free model, batch invariance of streaming, and
//! maps of the apartment's analytic field.

mod magmap_data;

use magmap_data::*;
use nalgebra::{DMatrix, Vector2, Vector3};
use navtwin::services::magmap::curlfree::{CurlFreeGp, CurlFreeOptions, CurlParams};
use navtwin::services::magmap::exact::{self, ExactOptions, Workspace};
use navtwin::services::magmap::individual::IndividualGp;
use navtwin::services::magmap::joint::JointGp;
use navtwin::services::magmap::kernel::SeParams;
use navtwin::services::magmap::memory::MemMeter;
use navtwin::services::magmap::reduced::{ReducedOptions, ReducedRankGp};
use navtwin::services::magmap::{FieldModel, MagmapError, Sample, StreamingModel, linalg};
use navtwin::sim::field::{Dipole, MagneticField};

fn truth_params() -> [SeParams; 3] {
    let p = |s, l| SeParams {
        sigma_se: s,
        length: l,
        sigma_const: 2.0,
        sigma_noise: 0.3,
    };
    [p(4.0, 0.6), p(6.0, 0.8), p(3.0, 0.5)]
}

fn finite(pred: &navtwin::services::magmap::Prediction) -> bool {
    pred.mean
        .iter()
        .chain(&pred.variance)
        .all(|v| v.iter().all(|x| x.is_finite()))
        && pred.variance.iter().all(|v| v.iter().all(|&x| x >= 0.0))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn blocked_cholesky_and_inverse_agree_with_nalgebra() {
    let n = 250; // spans several blocks and a ragged last one
    let pts = uniform_points(n, 3.0, 1);
    let k = DMatrix::from_fn(n, n, |i, j| {
        (-(pts[i] - pts[j]).norm_squared()).exp() + if i == j { 0.1 } else { 0.0 }
    });
    let reference = k.clone().cholesky().unwrap().l();
    let mut l = k.clone();
    let mut tmp = DMatrix::zeros(n, linalg::BLOCK);
    linalg::cholesky_in_place(&mut l, &mut tmp).unwrap();
    assert!((&l - &reference).amax() < 1e-10);
    linalg::invert_lower_in_place(&mut l, &mut tmp);
    let mut w = DMatrix::zeros(n, n);
    linalg::inverse_from_inv_factor(&l, &mut w);
    let eye = &k * &w;
    assert!((eye - DMatrix::identity(n, n)).amax() < 1e-8);
}

#[test]
fn indefinite_matrix_gets_jitter_and_a_warning_value() {
    // Rank-one matrix: semidefinite, Cholesky fails without jitter.
    let n = 20;
    let v = DMatrix::from_fn(n, 1, |i, _| 1.0 + i as f64);
    let k = &v * v.transpose();
    let mut a = DMatrix::zeros(n, n);
    let mut tmp = DMatrix::zeros(n, linalg::BLOCK);
    let jitter = linalg::cholesky_jitter(&mut a, &mut tmp, |m| m.copy_from(&k)).unwrap();
    assert!(jitter > 0.0);
    assert!(a.iter().all(|x| x.is_finite()));
}

#[test]
fn exact_gradient_matches_finite_differences() {
    let pts = uniform_points(150, 3.0, 2);
    let (samples, _) = gp_draw(&pts, &truth_params(), 3);
    let y = DMatrix::from_fn(150, 3, |i, c| samples[i].field[c]);
    let meter = MemMeter::new();
    let mut ws = Workspace::new(&meter, 150);
    let p = SeParams {
        sigma_se: 3.0,
        length: 0.7,
        sigma_const: 1.5,
        sigma_noise: 0.4,
    };
    for cols in [1, 3] {
        let y = y.columns(0, cols).clone_owned();
        let (_, g) = exact::neg_log_lik(&pts, &y, &p, &mut ws, true).unwrap();
        let t = p.to_log();
        for k in 0..4 {
            let h = 1e-5;
            let (mut tp, mut tm) = (t, t);
            tp[k] += h;
            tm[k] -= h;
            let fp = exact::neg_log_lik(&pts, &y, &SeParams::from_log(&tp), &mut ws, false)
                .unwrap()
                .0;
            let fm = exact::neg_log_lik(&pts, &y, &SeParams::from_log(&tm), &mut ws, false)
                .unwrap()
                .0;
            let fd = (fp - fm) / (2.0 * h);
            assert!(
                rel(g[k], fd) < 1e-5,
                "cols {cols} param {k}: analytic {} vs fd {fd}",
                g[k]
            );
        }
    }
}

#[test]
fn individual_recovers_known_hyperparameters() {
    let pts = uniform_points(500, 5.0, 4);
    let truth = truth_params();
    let (samples, _) = gp_draw(&pts, &truth, 5);
    let gp = IndividualGp::fit(&samples, &ExactOptions::default()).unwrap();
    for (c, (got, want)) in gp.params().iter().zip(&truth).enumerate() {
        assert!(
            rel(got.sigma_se, want.sigma_se) < 0.3,
            "axis {c} σ_SE {got:?}"
        );
        assert!(rel(got.length, want.length) < 0.15, "axis {c} ℓ {got:?}");
        assert!(
            rel(got.sigma_noise, want.sigma_noise) < 0.15,
            "axis {c} σ_n {got:?}"
        );
    }
    assert!(gp.report().evaluations > 10);
    assert!(gp.report().peak_bytes >= 2 * 8 * 500 * 500);
}

#[test]
fn joint_recovers_a_shared_kernel() {
    let pts = uniform_points(400, 5.0, 6);
    let p = SeParams {
        sigma_se: 5.0,
        length: 0.7,
        sigma_const: 2.0,
        sigma_noise: 0.3,
    };
    let (samples, _) = gp_draw(&pts, &[p; 3], 7);
    let gp = JointGp::fit(&samples, &ExactOptions::default()).unwrap();
    let got = gp.params();
    assert!(rel(got.sigma_se, 5.0) < 0.25, "{got:?}");
    assert!(rel(got.length, 0.7) < 0.1, "{got:?}");
    assert!(rel(got.sigma_noise, 0.3) < 0.1, "{got:?}");
}

#[test]
fn reduced_rank_recovers_known_hyperparameters() {
    let pts = uniform_points(800, 5.0, 8);
    let truth = truth_params();
    let (samples, _) = gp_draw(&pts, &truth, 9);
    let opt = ReducedOptions {
        basis: 900,
        margin: 1.5,
        ..ReducedOptions::default()
    };
    let lo = Vector2::new(0.0, 0.0);
    let hi = Vector2::new(5.0, 5.0);
    let gp = ReducedRankGp::fit(&samples, lo, hi, &opt).unwrap();
    for (c, (got, want)) in gp.params().iter().zip(&truth).enumerate() {
        assert!(
            rel(got.sigma_se, want.sigma_se) < 0.3,
            "axis {c} σ_SE {got:?}"
        );
        assert!(rel(got.length, want.length) < 0.15, "axis {c} ℓ {got:?}");
        assert!(
            rel(got.sigma_noise, want.sigma_noise) < 0.15,
            "axis {c} σ_n {got:?}"
        );
    }
}

fn fd_check(mut f: impl FnMut(&[f64; 4]) -> Option<(f64, [f64; 4])>, t: [f64; 4], tol: f64) {
    let (_, g) = f(&t).unwrap();
    for k in 0..4 {
        let h = 1e-5;
        let (mut tp, mut tm) = (t, t);
        tp[k] += h;
        tm[k] -= h;
        let fp = f(&tp).unwrap().0;
        let fd = (fp - f(&tm).unwrap().0) / (2.0 * h);
        assert!(
            rel(g[k], fd) < tol,
            "param {k}: analytic {} vs fd {fd}",
            g[k]
        );
    }
}

#[test]
fn reduced_rank_gradients_match_finite_differences() {
    let pts = uniform_points(300, 4.0, 10);
    let (samples, _) = gp_draw(&pts, &truth_params(), 11);
    let lo = Vector2::new(0.0, 0.0);
    let hi = Vector2::new(4.0, 4.0);
    let opt = ReducedOptions {
        basis: 300,
        ..ReducedOptions::default()
    };
    let mut gp = ReducedRankGp::new(lo, hi, &opt).unwrap();
    gp.accumulate(&samples).unwrap();
    let p = SeParams {
        sigma_se: 3.0,
        length: 0.8,
        sigma_const: 1.5,
        sigma_noise: 0.4,
    };
    for c in 0..3 {
        fd_check(
            |t| gp.neg_log_lik(c, &SeParams::from_log(t)),
            p.to_log(),
            1e-5,
        );
    }
    // Φᵀ Φ from the cosine moments equals the direct sum over design rows.
    let direct = {
        let b = gp.basis();
        let m = b.len();
        let mut a = DMatrix::<f64>::zeros(m, m);
        let mut row = vec![0.0; m];
        for s in &samples {
            b.values(s.position, &mut row);
            for j in 0..m {
                for i in j..m {
                    a[(i, j)] += row[i] * row[j];
                }
            }
        }
        a
    };
    let from_moments = gp.phi_t_phi().clone();
    let m = direct.nrows();
    let scale = direct.amax();
    for j in 0..m {
        for i in j..m {
            let d = (direct[(i, j)] - from_moments[(i + 1, j + 1)]).abs();
            assert!(
                d < 1e-9 * scale,
                "Φᵀ Φ[{i}, {j}]: {} vs {}",
                direct[(i, j)],
                from_moments[(i + 1, j + 1)]
            );
        }
    }
    let copt = CurlFreeOptions {
        basis: 300,
        ..CurlFreeOptions::default()
    };
    let mut cf = CurlFreeGp::new(lo, hi, &copt).unwrap();
    cf.accumulate(&samples).unwrap();
    let q = CurlParams {
        sigma_lin: 2.0,
        sigma_f: 3.0,
        length: 0.8,
        sigma_noise: 0.4,
    };
    fd_check(
        |t| cf.neg_log_lik(&CurlParams::from_log(t)),
        q.to_log(),
        1e-5,
    );
    // The gradient block's Φᵀ Φ from the moments equals the direct sum.
    let b = cf.basis().clone();
    let m = b.len();
    let mut direct = DMatrix::<f64>::zeros(m, m);
    let (mut gx, mut gy, mut gz) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for s in &samples {
        b.gradients(s.position, &mut gx, &mut gy, &mut gz);
        for j in 0..m {
            for i in j..m {
                direct[(i, j)] += gx[i] * gx[j] + gy[i] * gy[j];
            }
        }
    }
    let (h, _) = cf.phi_t_phi();
    let scale = direct.amax();
    for j in 0..m {
        for i in j..m {
            assert!(
                (direct[(i, j)] - h[(i + 2, j + 2)]).abs() < 1e-9 * scale,
                "gradient Φᵀ Φ[{i}, {j}]"
            );
        }
    }
}

#[test]
fn reduced_rank_matches_the_exact_gp() {
    // 600 training and 200 test points from one draw of the known GP.
    let truth = truth_params();
    let mut all = uniform_points(600, 4.0, 12);
    all.extend(uniform_points(200, 4.0, 14));
    let (all_samples, clean) = gp_draw(&all, &truth, 13);
    let train = &all_samples[..600];
    let (test, truth_test) = (&all[600..], &clean[600..]);
    let exact = IndividualGp::fit(train, &ExactOptions::default()).unwrap();
    let params = exact.params();
    // The same data and hyperparameters in reduced-rank form.
    let opt = ReducedOptions {
        basis: 1200,
        margin: 1.5,
        fixed: Some(params),
        ..ReducedOptions::default()
    };
    let rr =
        ReducedRankGp::fit(train, Vector2::new(0.0, 0.0), Vector2::new(4.0, 4.0), &opt).unwrap();
    let pe = exact.predict(test);
    let pr = rr.predict(test);
    let me = mse(&pe.mean, truth_test);
    let mr = mse(&pr.mean, truth_test);
    for c in 0..3 {
        assert!(
            rel(mr[c], me[c]) < 0.05,
            "axis {c}: reduced {} vs exact {}",
            mr[c],
            me[c]
        );
        let sd = pe.variance.iter().map(|v| v[c]).sum::<f64>() / 200.0;
        let sr = pr.variance.iter().map(|v| v[c]).sum::<f64>() / 200.0;
        assert!(rel(sr, sd) < 0.1, "axis {c}: variance {sr} vs {sd}");
    }
}

/// A dipole-sum field under a 4 × 4 m floor (sources 0.4–0.65 m below the
/// sensor plane at z = 0.2 m) plus an Earth field.
fn dipole_field() -> MagneticField {
    let mut f = MagneticField::earth_only(Vector3::new(0.0, 19.4e-6, -45.3e-6));
    let spots = [
        (0.7, 0.8, -0.1, [0.3, -0.2, 0.5]),
        (2.1, 1.2, -0.2, [-0.4, 0.5, -0.3]),
        (3.3, 0.6, -0.05, [0.2, 0.2, 0.4]),
        (1.2, 2.8, -0.15, [0.5, 0.1, -0.4]),
        (2.8, 3.1, -0.2, [-0.3, -0.5, 0.6]),
        (0.4, 3.5, 0.0, [0.1, 0.3, 0.2]),
        (3.6, 2.2, -0.1, [0.4, -0.4, -0.2]),
        (2.0, 2.0, -0.25, [0.0, 0.6, 0.8]),
    ];
    for (x, y, z, m) in spots {
        f.dipoles.push(Dipole {
            position: Vector3::new(x, y, z - 0.2),
            moment: Vector3::from(m) * 20.0,
        });
    }
    f
}

#[test]
fn curl_free_prediction_has_zero_curl() {
    let field = dipole_field();
    let pts: Vec<Vector2<f64>> = uniform_points(800, 4.0, 15);
    let samples = survey(&field, &pts, SENSOR_Z, NOISE_UT, 16);
    let cf = CurlFreeGp::fit(
        &samples,
        Vector2::zeros(),
        Vector2::new(4.0, 4.0),
        &CurlFreeOptions::default(),
    )
    .unwrap();
    let ind = ReducedRankGp::fit(
        &samples,
        Vector2::zeros(),
        Vector2::new(4.0, 4.0),
        &ReducedOptions::default(),
    )
    .unwrap();
    let h = 1e-3;
    let curl = |m: &dyn FieldModel| {
        let (mut c2, mut g2) = (0.0, 0.0);
        for p in uniform_points(100, 4.0, 17)
            .iter()
            .map(|p| p * 0.8 + Vector2::new(0.4, 0.4))
        {
            let q = [
                p + Vector2::new(h, 0.0),
                p - Vector2::new(h, 0.0),
                p + Vector2::new(0.0, h),
                p - Vector2::new(0.0, h),
            ];
            let b = m.predict(&q).mean;
            let dby_dx = (b[0].y - b[1].y) / (2.0 * h);
            let dbx_dy = (b[2].x - b[3].x) / (2.0 * h);
            let dbx_dx = (b[0].x - b[1].x) / (2.0 * h);
            c2 += (dby_dx - dbx_dy).powi(2);
            g2 += dbx_dx.powi(2) + dby_dx.powi(2) + dbx_dy.powi(2);
        }
        (c2 / g2).sqrt()
    };
    let rc = curl(&cf);
    let ri = curl(&ind);
    assert!(rc < 1e-5, "curl-free model: relative curl {rc}");
    assert!(ri > 1e-3, "the per-axis model is not curl-free: {ri}");
}

#[test]
fn curl_free_at_least_as_accurate_as_individual_on_unseen_paths() {
    let field = dipole_field();
    // Straight passes along x, 0.2 m apart; even passes train, odd test.
    let (mut train, mut test) = (Vec::new(), Vec::new());
    for r in 0..25 {
        let y = 0.2 + 0.15 * r as f64;
        for k in 0..(if r % 2 == 0 { 72 } else { 36 }) {
            let x = 0.2 + 3.6 * (k as f64 + 0.5) / if r % 2 == 0 { 72.0 } else { 36.0 };
            if r % 2 == 0 {
                train.push(Vector2::new(x, y))
            } else {
                test.push(Vector2::new(x, y))
            }
        }
    }
    let samples = survey(&field, &train, SENSOR_Z, NOISE_UT, 18);
    let truth: Vec<Vector3<f64>> = test
        .iter()
        .map(|&p| field_ut(&field, p, SENSOR_Z))
        .collect();
    let ind = IndividualGp::fit(&samples, &ExactOptions::default()).unwrap();
    let cf = CurlFreeGp::fit(
        &samples,
        Vector2::zeros(),
        Vector2::new(4.0, 4.0),
        &CurlFreeOptions::default(),
    )
    .unwrap();
    let mi = mse(&ind.predict(&test).mean, &truth);
    let mc = mse(&cf.predict(&test).mean, &truth);
    let var = variance(&truth);
    eprintln!(
        "unseen passes: individual {mi:?} ({:.1} s), curl-free {mc:?} ({:.1} s), field variance {var:?}",
        ind.report().fit_seconds,
        cf.report().fit_seconds
    );
    assert!(
        mc.sum() <= mi.sum(),
        "curl-free {mc:?} vs individual {mi:?}"
    );
    for c in 0..3 {
        assert!(
            mc[c] < 0.2 * var[c],
            "axis {c}: {} vs variance {}",
            mc[c],
            var[c]
        );
    }
}

#[test]
fn streaming_in_batches_equals_one_batch() {
    let field = dipole_field();
    let pts = uniform_points(500, 4.0, 19);
    let samples = survey(&field, &pts, SENSOR_Z, NOISE_UT, 20);
    let (lo, hi) = (Vector2::zeros(), Vector2::new(4.0, 4.0));
    let probe = uniform_points(50, 4.0, 21);
    let close = |a: &navtwin::services::magmap::Prediction,
                 b: &navtwin::services::magmap::Prediction| {
        for (x, y) in a
            .mean
            .iter()
            .zip(&b.mean)
            .chain(a.variance.iter().zip(&b.variance))
        {
            assert!((x - y).amax() <= 1e-7 * (1.0 + y.amax()), "{x:?} vs {y:?}");
        }
    };
    let opt = ReducedOptions {
        basis: 200,
        ..ReducedOptions::default()
    };
    let one = ReducedRankGp::fit(&samples, lo, hi, &opt).unwrap();
    let mut many = ReducedRankGp::new(lo, hi, &opt).unwrap();
    for b in samples.chunks(37) {
        many.accumulate(b).unwrap();
    }
    many.solve().unwrap();
    assert_eq!(many.count(), 500);
    close(&many.predict(&probe), &one.predict(&probe));
    let copt = CurlFreeOptions {
        basis: 200,
        ..CurlFreeOptions::default()
    };
    let one = CurlFreeGp::fit(&samples, lo, hi, &copt).unwrap();
    let mut many = CurlFreeGp::new(lo, hi, &copt).unwrap();
    for b in samples.chunks(23) {
        many.accumulate(b).unwrap();
    }
    many.solve().unwrap();
    close(&many.predict(&probe), &one.predict(&probe));
}

#[test]
fn apartment_maps_beat_the_field_variance() {
    let world = apartment();
    let mask = FreeMask::new(&world, 0.05, 0.12);
    let (path, _) = lawnmower(&mask, 0.25, 0.05);
    let samples = survey(&world.field, &path, SENSOR_Z, NOISE_UT, 22);
    let (lo, hi) = mask.bounds();
    // Unseen points between the passes.
    let (test, _) = lawnmower(&mask, 0.25, 0.1);
    let test: Vec<Vector2<f64>> = test
        .iter()
        .map(|p| p + Vector2::new(0.0, 0.125))
        .filter(|p| mask.is_free(*p))
        .collect();
    let truth: Vec<Vector3<f64>> = test
        .iter()
        .map(|&p| field_ut(&world.field, p, SENSOR_Z))
        .collect();
    let var = variance(&truth);
    let thin: Vec<Sample> = samples.iter().step_by(3).copied().collect();
    let models: Vec<Box<dyn FieldModel>> = vec![
        Box::new(IndividualGp::fit(&thin, &ExactOptions::default()).unwrap()),
        Box::new(JointGp::fit(&thin, &ExactOptions::default()).unwrap()),
        Box::new(ReducedRankGp::fit(&samples, lo, hi, &ReducedOptions::default()).unwrap()),
        Box::new(CurlFreeGp::fit(&samples, lo, hi, &CurlFreeOptions::default()).unwrap()),
    ];
    for m in &models {
        let pred = m.predict(&test);
        assert!(finite(&pred), "{}", m.name());
        let e = mse(&pred.mean, &truth);
        eprintln!(
            "{}: mse {e:?} (variance {var:?}), {:?}",
            m.name(),
            m.hyperparameters()
        );
        for c in 0..3 {
            assert!(
                e[c] < 0.1 * var[c],
                "{} axis {c}: mse {} vs variance {}",
                m.name(),
                e[c],
                var[c]
            );
        }
    }
}

#[test]
fn duplicates_and_single_points_give_finite_maps() {
    let field = dipole_field();
    let probe = uniform_points(30, 4.0, 23);
    let p = Vector2::new(1.0, 1.0);
    let dup = survey(&field, &[p; 12], SENSOR_Z, NOISE_UT, 24);
    for m in [
        Box::new(IndividualGp::fit(&dup, &ExactOptions::default()).unwrap()) as Box<dyn FieldModel>,
        Box::new(JointGp::fit(&dup, &ExactOptions::default()).unwrap()),
        Box::new(
            ReducedRankGp::fit(
                &dup,
                Vector2::zeros(),
                Vector2::new(4.0, 4.0),
                &ReducedOptions {
                    basis: 100,
                    ..ReducedOptions::default()
                },
            )
            .unwrap(),
        ),
        Box::new(
            CurlFreeGp::fit(
                &dup,
                Vector2::zeros(),
                Vector2::new(4.0, 4.0),
                &CurlFreeOptions {
                    basis: 100,
                    ..CurlFreeOptions::default()
                },
            )
            .unwrap(),
        ),
    ] {
        assert!(finite(&m.predict(&probe)), "{} on duplicates", m.name());
    }
    let one = &dup[..1];
    assert_eq!(
        IndividualGp::fit(one, &ExactOptions::default()).unwrap_err(),
        MagmapError::TooFewPoints { got: 1, needed: 4 }
    );
    // A streaming model with fixed hyperparameters takes a single reading.
    let sp = SeParams {
        sigma_se: 5.0,
        length: 0.5,
        sigma_const: 50.0,
        sigma_noise: 0.1,
    };
    let mut rr = ReducedRankGp::new(
        Vector2::zeros(),
        Vector2::new(4.0, 4.0),
        &ReducedOptions {
            fixed: Some([sp; 3]),
            ..ReducedOptions::default()
        },
    )
    .unwrap();
    rr.accumulate(one).unwrap();
    rr.solve().unwrap();
    assert!(finite(&rr.predict(&probe)));
    let cp = CurlParams {
        sigma_lin: 50.0,
        sigma_f: 2.0,
        length: 0.5,
        sigma_noise: 0.1,
    };
    let mut cf = CurlFreeGp::new(
        Vector2::zeros(),
        Vector2::new(4.0, 4.0),
        &CurlFreeOptions {
            fixed: Some(cp),
            ..CurlFreeOptions::default()
        },
    )
    .unwrap();
    cf.accumulate(one).unwrap();
    cf.solve().unwrap();
    let pred = cf.predict(&probe);
    assert!(finite(&pred));
    let mut bad = dup.clone();
    bad[3].field.x = f64::NAN;
    assert_eq!(
        JointGp::fit(&bad, &ExactOptions::default()).unwrap_err(),
        MagmapError::NotFinite {
            index: 3,
            what: "field"
        }
    );
}

#[test]
fn per_axis_models_learn_z_from_every_reading_and_xy_where_kept() {
    use navtwin::base::pose::Pose2;
    use navtwin::services::magmap::readings::SurveyReading;
    use navtwin::services::magmap::select::{ModelKind, ModelSpec};
    let field = dipole_field();
    let pts = uniform_points(240, 4.0, 30);
    let samples = survey(&field, &pts, SENSOR_Z, NOISE_UT, 31);
    // Every other reading keeps z only (the survey's thesis_mode).
    let readings: Vec<SurveyReading> = samples
        .iter()
        .enumerate()
        .map(|(i, s)| SurveyReading {
            time: i as f64,
            pose: Pose2::new(s.position.x, s.position.y, 0.0),
            sensor: s.position,
            bx: (i % 2 == 0).then_some(s.field.x),
            by: (i % 2 == 0).then_some(s.field.y),
            bz: s.field.z,
            truth: None,
            odom: None,
        })
        .collect();
    let complete: Vec<Sample> = samples.iter().step_by(2).copied().collect();
    let probe = uniform_points(40, 4.0, 32);
    let (lo, hi) = (Vector2::zeros(), Vector2::new(4.0, 4.0));
    for kind in [ModelKind::Individual, ModelKind::ReducedRank] {
        let spec = ModelSpec {
            kind,
            basis: Some(300),
            noise_floor: None,
            domain: (lo, hi),
        };
        let counts = spec.counts(&readings);
        assert_eq!((counts.xy, counts.z), (120, 240));
        let mixed = spec.fit(&readings).unwrap().predict(&probe);
        // The same model fitted on the complete readings alone (x, y) and on
        // every reading (z) gives the same maps, axis by axis.
        let all: Vec<Sample> = samples.clone();
        let full = spec.fit_samples(&complete).unwrap().predict(&probe);
        let every = spec.fit_samples(&all).unwrap().predict(&probe);
        for i in 0..probe.len() {
            for c in 0..2 {
                assert!(
                    (mixed.mean[i][c] - full.mean[i][c]).abs() < 1e-9,
                    "{kind:?} axis {c}"
                );
                assert!((mixed.variance[i][c] - full.variance[i][c]).abs() < 1e-9);
            }
            assert!(
                (mixed.mean[i].z - every.mean[i].z).abs() < 1e-9,
                "{kind:?} z: {} vs {}",
                mixed.mean[i].z,
                every.mean[i].z
            );
        }
    }
}

#[test]
fn a_field_finer_than_the_basis_resolves_is_warned_of() {
    // Bumps of width `width` in a 2 m × 2 m square sampled every 0.05 m;
    // m = 64 resolves about 0.4 m.
    let samples = |width: f64| -> Vec<Sample> {
        let bumps = [(0.6, 0.6), (1.4, 1.2), (0.8, 1.5)];
        (0..=40)
            .flat_map(|i| (0..=40).map(move |j| Vector2::new(i as f64 * 0.05, j as f64 * 0.05)))
            .map(|p| Sample {
                position: p,
                field: Vector3::repeat(
                    bumps
                        .iter()
                        .map(|&(x, y)| {
                            let d2 = (p - Vector2::new(x, y)).norm_squared();
                            3.0 * (-d2 / (2.0 * width * width)).exp()
                        })
                        .sum(),
                ),
            })
            .collect()
    };
    let opt = ReducedOptions {
        basis: 64,
        ..ReducedOptions::default()
    };
    let fit = |width: f64| {
        ReducedRankGp::fit(
            &samples(width),
            Vector2::new(0.0, 0.0),
            Vector2::new(2.0, 2.0),
            &opt,
        )
        .expect("fits")
    };
    let fine = fit(0.15);
    let w = &fine.report().warnings;
    assert_eq!(w.len(), 3, "one per axis: {w:?}");
    assert!(
        w[0].contains("lower bound") && w[0].contains("--basis"),
        "{w:?}"
    );
    let coarse = fit(0.5);
    assert!(
        coarse.report().warnings.is_empty(),
        "{:?}",
        coarse.report().warnings
    );
    assert!(coarse.params()[0].length > 1.01 * fine.params()[0].length);
}
