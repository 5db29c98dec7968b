//! Magnetic SLAM as an extended Kalman filter over the robot's pose and the
//! weights of the reduced-rank curl-free field model (Viset, Helmons & Kok
//! 2022): the state is [x, y, θ, a, c] with a the (B_x, B_y) block's
//! weights [e_x, e_y, ∂φ_j] and c the B_z block's [e_z, φ_j] of
//! [`crate::services::magmap::curlfree`], their prior the model's spectral densities.
//! Odometry moves the pose (the weights stay: the field is static); each
//! magnetometer reading updates pose and map together through the
//! measurement's Jacobian, which needs the basis's second derivatives (the
//! field's gradient) for the pose.
//!
//! Costs: a prediction is O(n) (only the pose rows change), an update
//! O(n²) with n = 2m + 6 for m basis functions.

use nalgebra::{DMatrix, DVector, Matrix3, Vector2, Vector3};

use crate::base::pose::{Pose2, wrap_angle};
use crate::robot::Mount;
use crate::services::magmap::basis::{Jet, LaplaceBasis};
use crate::services::magmap::curlfree::{CurlParams, prior_log_variances};
use crate::services::magmap::linalg::{gemm_nn, gemm_nt};

/// Updates between symmetrisations of the covariance (rounding drift).
const SYMMETRISE_EVERY: u64 = 50;

/// The filter.
#[derive(Debug, Clone)]
pub struct FieldSlam {
    basis: LaplaceBasis,
    mount: Mount,
    noise2: f64,
    state: DVector<f64>,
    cov: DMatrix<f64>,
    jet: Jet,
    ht: DMatrix<f64>,
    pht: DMatrix<f64>,
    updates: u64,
}

/// Index of the first horizontal-block weight in the state.
const A0: usize = 3;

impl FieldSlam {
    /// A filter on `basis` with the field hyperparameters `params` (its
    /// `sigma_noise` the reading's per-axis σ), the magnetometer at
    /// `mount`, the robot at `pose` with variances `pose_var` (x, y, θ).
    pub fn new(
        basis: LaplaceBasis,
        params: &CurlParams,
        mount: Mount,
        pose: Pose2,
        pose_var: [f64; 3],
    ) -> FieldSlam {
        let (lh, lv) = prior_log_variances(&basis, params);
        let n = 3 + lh.len() + lv.len();
        let mut state = DVector::zeros(n);
        state[0] = pose.x;
        state[1] = pose.y;
        state[2] = pose.yaw;
        let mut cov = DMatrix::zeros(n, n);
        for (k, v) in pose_var.iter().enumerate() {
            cov[(k, k)] = *v;
        }
        for (k, l) in lh.iter().chain(&lv).enumerate() {
            cov[(3 + k, 3 + k)] = l.exp();
        }
        FieldSlam {
            basis,
            mount,
            noise2: params.sigma_noise * params.sigma_noise,
            state,
            cov,
            jet: Jet::default(),
            ht: DMatrix::zeros(n, 3),
            pht: DMatrix::zeros(n, 3),
            updates: 0,
        }
    }

    /// Length of the state.
    pub fn len(&self) -> usize {
        self.state.len()
    }

    /// Always false: the state holds at least the pose.
    pub fn is_empty(&self) -> bool {
        self.state.is_empty()
    }

    /// Number of basis functions.
    pub fn basis(&self) -> &LaplaceBasis {
        &self.basis
    }

    fn split(&self) -> (usize, usize) {
        let m = self.basis.len();
        (A0 + m + 2, m + 1)
    }

    /// The pose estimate.
    pub fn pose(&self) -> Pose2 {
        Pose2::new(self.state[0], self.state[1], wrap_angle(self.state[2]))
    }

    /// The pose covariance (x, y, θ).
    pub fn pose_cov(&self) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| self.cov[(i, j)]))
    }

    /// Puts the robot at `pose` with variances `var`, independent of the map.
    pub fn set_pose(&mut self, pose: Pose2, var: [f64; 3]) {
        let n = self.len();
        for (i, v) in var.iter().enumerate() {
            for j in 0..n {
                self.cov[(i, j)] = 0.0;
                self.cov[(j, i)] = 0.0;
            }
            self.cov[(i, i)] = *v;
        }
        self.state[0] = pose.x;
        self.state[1] = pose.y;
        self.state[2] = pose.yaw;
    }

    /// Moves the pose by `delta` (robot frame: forward, left, turn) with the
    /// motion's variances `var` (along, across, yaw; robot frame).
    pub fn predict(&mut self, delta: &Pose2, var: [f64; 3]) {
        let th = self.state[2];
        let (s, c) = th.sin_cos();
        self.state[0] += c * delta.x - s * delta.y;
        self.state[1] += s * delta.x + c * delta.y;
        self.state[2] += delta.yaw;
        let f = Matrix3::new(
            1.0,
            0.0,
            -s * delta.x - c * delta.y,
            0.0,
            1.0,
            c * delta.x - s * delta.y,
            0.0,
            0.0,
            1.0,
        );
        let n = self.len();
        // Pose rows and columns: P_pw ← F P_pw, P_pp ← F P_pp Fᵀ + Q.
        for j in 3..n {
            let col = Vector3::new(self.cov[(0, j)], self.cov[(1, j)], self.cov[(2, j)]);
            let moved = f * col;
            for i in 0..3 {
                self.cov[(i, j)] = moved[i];
                self.cov[(j, i)] = moved[i];
            }
        }
        let pp = Matrix3::from_fn(|i, j| self.cov[(i, j)]);
        let mut pp = f * pp * f.transpose();
        let heading = th + delta.yaw / 2.0;
        let (sh, ch) = heading.sin_cos();
        let rot = nalgebra::Matrix2::new(ch, -sh, sh, ch);
        let q = rot * nalgebra::Matrix2::new(var[0], 0.0, 0.0, var[1]) * rot.transpose();
        for i in 0..2 {
            for j in 0..2 {
                pp[(i, j)] += q[(i, j)];
            }
        }
        pp[(2, 2)] += var[2];
        for i in 0..3 {
            for j in 0..3 {
                self.cov[(i, j)] = pp[(i, j)];
            }
        }
    }

    /// The field the state predicts at the sensor of pose `(x, y, θ)`:
    /// map-frame mean (µT) and its derivatives by the sensor position,
    /// after [`LaplaceBasis::jet`] at that position.
    fn field_and_gradient(&self) -> (Vector3<f64>, [[f64; 2]; 3]) {
        let (hz0, _) = self.split();
        let s = &self.state;
        let j = &self.jet;
        let (mut bx, mut by, mut bz) = (s[A0], s[A0 + 1], s[hz0]);
        let mut g = [[0.0; 2]; 3];
        for k in 0..self.basis.len() {
            let a = s[A0 + 2 + k];
            let c = s[hz0 + 1 + k];
            bx += a * j.dx[k];
            by += a * j.dy[k];
            bz += c * j.value[k];
            g[0][0] += a * j.dxx[k];
            g[0][1] += a * j.dxy[k];
            g[1][0] += a * j.dxy[k];
            g[1][1] += a * j.dyy[k];
            g[2][0] += c * j.dx[k];
            g[2][1] += c * j.dy[k];
        }
        (Vector3::new(bx, by, bz), g)
    }

    /// Where the sensor is and its field-frame yaw, from the state's pose.
    fn sensor(&self) -> (Vector2<f64>, f64, [f64; 2]) {
        let th = self.state[2];
        let (s, c) = th.sin_cos();
        let (mx, my) = (self.mount.x, self.mount.y);
        let p = Vector2::new(
            self.state[0] + c * mx - s * my,
            self.state[1] + s * mx + c * my,
        );
        (p, th + self.mount.yaw, [-s * mx - c * my, c * mx - s * my])
    }

    /// The reading the state predicts (sensor frame, µT).
    pub fn predicted_reading(&mut self) -> Vector3<f64> {
        let (p, psi, _) = self.sensor();
        self.basis.jet(p, &mut self.jet);
        let (b, _) = self.field_and_gradient();
        let (s, c) = psi.sin_cos();
        Vector3::new(c * b.x + s * b.y, -s * b.x + c * b.y, b.z)
    }

    /// Updates pose and map by `reading` (calibrated, sensor frame, µT);
    /// returns the innovation's squared Mahalanobis length.
    pub fn update(&mut self, reading: Vector3<f64>) -> f64 {
        let (p, psi, dp_dth) = self.sensor();
        self.basis.jet(p, &mut self.jet);
        let (b, g) = self.field_and_gradient();
        let (s, c) = psi.sin_cos();
        let h = Vector3::new(c * b.x + s * b.y, -s * b.x + c * b.y, b.z);
        // ∂h/∂p, the map-frame gradient rotated into the sensor frame.
        let dh_dp = [
            [c * g[0][0] + s * g[1][0], c * g[0][1] + s * g[1][1]],
            [-s * g[0][0] + c * g[1][0], -s * g[0][1] + c * g[1][1]],
            g[2],
        ];
        let (hz0, _) = self.split();
        let m = self.basis.len();
        self.ht.fill(0.0);
        for (r, d) in dh_dp.iter().enumerate() {
            self.ht[(0, r)] = d[0];
            self.ht[(1, r)] = d[1];
            self.ht[(2, r)] = d[0] * dp_dth[0] + d[1] * dp_dth[1];
        }
        // The rotation's own derivative by θ: ∂(Rᵀ b)/∂ψ = (h_y, −h_x, 0).
        self.ht[(2, 0)] += h.y;
        self.ht[(2, 1)] -= h.x;
        let (gx, gy) = (&self.jet.dx, &self.jet.dy);
        self.ht[(A0, 0)] = c;
        self.ht[(A0, 1)] = -s;
        self.ht[(A0 + 1, 0)] = s;
        self.ht[(A0 + 1, 1)] = c;
        for k in 0..m {
            self.ht[(A0 + 2 + k, 0)] = c * gx[k] + s * gy[k];
            self.ht[(A0 + 2 + k, 1)] = -s * gx[k] + c * gy[k];
        }
        self.ht[(hz0, 2)] = 1.0;
        for k in 0..m {
            self.ht[(hz0 + 1 + k, 2)] = self.jet.value[k];
        }
        gemm_nn(1.0, &self.cov, &self.ht, 0.0, &mut self.pht);
        let mut sm = Matrix3::from_fn(|i, j| {
            (0..self.len())
                .map(|k| self.ht[(k, i)] * self.pht[(k, j)])
                .sum::<f64>()
        });
        for i in 0..3 {
            sm[(i, i)] += self.noise2;
        }
        let sm = (sm + sm.transpose()) * 0.5;
        let Some(chol) = sm.cholesky() else {
            return f64::INFINITY;
        };
        let nu = reading - h;
        let s_inv_nu = chol.solve(&nu);
        let nis = nu.dot(&s_inv_nu);
        // K = PHᵀ S⁻¹; x += K ν; P −= W Wᵀ with W = PHᵀ L⁻ᵀ.
        let gain = &self.pht * s_inv_nu;
        self.state += gain;
        let l = chol.l();
        let l_inv_t = l
            .try_inverse()
            .map(|li| li.transpose())
            .unwrap_or_else(Matrix3::zeros);
        let l_inv_t = DMatrix::from_fn(3, 3, |i, j| l_inv_t[(i, j)]);
        let mut w = DMatrix::zeros(self.len(), 3);
        gemm_nn(1.0, &self.pht, &l_inv_t, 0.0, &mut w);
        gemm_nt(-1.0, &w, &w, 1.0, &mut self.cov);
        self.updates += 1;
        if self.updates.is_multiple_of(SYMMETRISE_EVERY) {
            let n = self.len();
            for i in 0..n {
                for j in 0..i {
                    let v = 0.5 * (self.cov[(i, j)] + self.cov[(j, i)]);
                    self.cov[(i, j)] = v;
                    self.cov[(j, i)] = v;
                }
            }
        }
        nis
    }

    /// The map: mean and variance of the noise-free field at `points`,
    /// from the weights' mean and covariance, in batches of design columns
    /// (the variance of a batch is one matrix product).
    pub fn field_at(&self, points: &[Vector2<f64>]) -> crate::services::magmap::Prediction {
        const BATCH: usize = 256;
        let (hz0, mv) = self.split();
        let m = self.basis.len();
        let mh = m + 2;
        let wa = self.cov.view((A0, A0), (mh, mh)).into_owned();
        let wc = self.cov.view((hz0, hz0), (mv, mv)).into_owned();
        let ma = self.state.rows(A0, mh);
        let mc = self.state.rows(hz0, mv);
        let mut out = crate::services::magmap::Prediction::default();
        let mut jet = Jet::default();
        for chunk in points.chunks(BATCH) {
            let k = chunk.len();
            // Columns 2i and 2i + 1: B_x and B_y rows of point i; B_z apart.
            let mut rh = DMatrix::zeros(mh, 2 * k);
            let mut rv = DMatrix::zeros(mv, k);
            for (i, p) in chunk.iter().enumerate() {
                self.basis.jet(*p, &mut jet);
                rh[(0, 2 * i)] = 1.0;
                rh[(1, 2 * i + 1)] = 1.0;
                rv[(0, i)] = 1.0;
                for j in 0..m {
                    rh[(2 + j, 2 * i)] = jet.dx[j];
                    rh[(2 + j, 2 * i + 1)] = jet.dy[j];
                    rv[(1 + j, i)] = jet.value[j];
                }
            }
            let mut th = DMatrix::zeros(mh, 2 * k);
            let mut tv = DMatrix::zeros(mv, k);
            gemm_nn(1.0, &wa, &rh, 0.0, &mut th);
            gemm_nn(1.0, &wc, &rv, 0.0, &mut tv);
            for i in 0..k {
                let (cx, cy, cz) = (rh.column(2 * i), rh.column(2 * i + 1), rv.column(i));
                out.mean
                    .push(Vector3::new(cx.dot(&ma), cy.dot(&ma), cz.dot(&mc)));
                out.variance.push(Vector3::new(
                    cx.dot(&th.column(2 * i)).max(0.0),
                    cy.dot(&th.column(2 * i + 1)).max(0.0),
                    cz.dot(&tv.column(i)).max(0.0),
                ));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filter() -> FieldSlam {
        let basis = LaplaceBasis::new(
            Vector2::new(-1.0, -1.0),
            Vector2::new(1.0, 1.0),
            0.3,
            None,
            60,
        )
        .unwrap();
        let params = CurlParams {
            sigma_lin: 20.0,
            sigma_f: 3.0,
            length: 0.6,
            sigma_noise: 0.5,
        };
        let mount = Mount {
            x: -0.18,
            y: 0.0,
            z: 0.2,
            yaw: 0.0,
        };
        FieldSlam::new(basis, &params, mount, Pose2::new(0.2, -0.1, 0.4), [1e-4; 3])
    }

    /// The Jacobian the update builds against central differences of the
    /// predicted reading, for pose and weights.
    #[test]
    fn the_measurement_jacobian_matches_finite_differences() {
        let mut f = filter();
        // Some field in the weights.
        for k in 0..f.len() - 3 {
            f.state[3 + k] = ((k * 37) % 11) as f64 * 0.3 - 1.5;
        }
        let saved = f.clone();
        f.update(Vector3::zeros());
        let ht = f.ht.clone();
        for k in [0, 1, 2, 3, 4, 5, 9, f.len() - 1] {
            let mut plus = saved.clone();
            let mut minus = saved.clone();
            let h = 1e-6;
            plus.state[k] += h;
            minus.state[k] -= h;
            let d = (plus.predicted_reading() - minus.predicted_reading()) / (2.0 * h);
            for r in 0..3 {
                assert!(
                    (d[r] - ht[(k, r)]).abs() < 1e-5 * (1.0 + d[r].abs()),
                    "state {k}, row {r}: {} vs {}",
                    d[r],
                    ht[(k, r)]
                );
            }
        }
    }

    #[test]
    fn the_map_at_the_sensor_is_what_the_reading_predicts() {
        let mut f = filter();
        for k in 0..f.len() - 3 {
            f.state[3 + k] = ((k * 13) % 7) as f64 * 0.2 - 0.6;
        }
        // Heading 0.4: the map-frame field is the reading turned back.
        let (p, psi, _) = f.sensor();
        let r = f.predicted_reading();
        let map = f.field_at(&[p, Vector2::new(0.5, 0.5)]);
        let (s, c) = psi.sin_cos();
        let b = map.mean[0];
        assert!((c * b.x + s * b.y - r.x).abs() < 1e-9);
        assert!((-s * b.x + c * b.y - r.y).abs() < 1e-9 && (b.z - r.z).abs() < 1e-9);
        // With no reading yet the variance is the prior's, the same for x and y
        // where the basis is symmetric (the box's centre).
        let v = f.field_at(&[Vector2::new(0.0, 0.0)]).variance[0];
        assert!(v.x > 0.0 && (v.x - v.y).abs() < 1e-6 * v.x, "{v:?}");
    }

    #[test]
    fn a_reading_pulls_the_constant_field_and_shrinks_its_variance() {
        let mut f = filter();
        let before = f.cov[(A0, A0)];
        let reading = Vector3::new(18.0, 5.0, -44.0);
        for _ in 0..20 {
            f.update(reading);
        }
        let got = f.predicted_reading();
        assert!((got - reading).norm() < 0.5, "{got:?}");
        assert!(f.cov[(A0, A0)] < 0.1 * before);
        // The pose is known well: it barely moves.
        assert!(f.pose().distance(&Pose2::new(0.2, -0.1, 0.4)) < 0.05);
    }
}
