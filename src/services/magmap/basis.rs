//! Laplace eigenfunctions with Dirichlet boundaries on a box, the
//! Hilbert-space basis of Solin & Särkkä (2020), and the SE spectral
//! density that weights them.
//!
//! On [−L₁, L₁] × … × [−L_d, L_d] (inputs centred on the box) the
//! eigenfunctions are φ_j(x) = Π_k L_k^{−½} sin(π j_k (x_k + L_k) / 2L_k)
//! with eigenvalues λ_j = Σ_k (π j_k / 2L_k)². The `m` multi-indices with the
//! smallest λ are kept (a "spherical" truncation). A 3-D box evaluates its
//! functions on the plane z = 0 through its centre (the sensor plane).

use nalgebra::Vector2;

use crate::services::magmap::MagmapError;

/// `ℓ · ω_max` below which the basis cannot resolve an SE kernel: the sizing
/// rule m ≥ 1.75 L / ℓ per dimension (Riutort-Mayol et al. 2023) written
/// with ω_max = π m / 2L.
pub const RESOLUTION: f64 = 1.75 * std::f64::consts::FRAC_PI_2;

/// The truncated eigenbasis of a box.
#[derive(Debug, Clone, PartialEq)]
pub struct LaplaceBasis {
    center: Vector2<f64>,
    half: Vec<f64>,
    index: Vec<[usize; 3]>,
    lambda: Vec<f64>,
    jmax: [usize; 3],
}

impl LaplaceBasis {
    /// The `m` lowest eigenfunctions of the rectangle `[min, max]` grown by
    /// `margin` on every side; with `half_z = Some(h)` the box is 3-D with
    /// z half-width `h` around the sensor plane.
    pub fn new(
        min: Vector2<f64>,
        max: Vector2<f64>,
        margin: f64,
        half_z: Option<f64>,
        m: usize,
    ) -> Result<LaplaceBasis, MagmapError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let hx = 0.5 * (max.x - min.x) + margin;
        let hy = 0.5 * (max.y - min.y) + margin;
        if !ok(hx) || !ok(hy) || !margin.is_finite() || margin < 0.0 || m == 0 {
            return Err(MagmapError::BadOption(format!(
                "domain [{min:?}, {max:?}] with margin {margin} and {m} functions"
            )));
        }
        let mut half = vec![hx, hy];
        if let Some(h) = half_z {
            if !ok(h) {
                return Err(MagmapError::BadOption(format!("z half-width {h}")));
            }
            half.push(h);
        }
        let d = half.len();
        let lmin = half.iter().cloned().fold(f64::INFINITY, f64::min);
        let root = (m as f64).powf(1.0 / d as f64);
        let mut jmax = [1usize; 3];
        for k in 0..d {
            jmax[k] = ((root * half[k] / lmin).ceil() as usize + 1).min(4 * m + 1);
        }
        let mut all: Vec<([usize; 3], f64)> = Vec::new();
        for a in 1..=jmax[0] {
            for b in 1..=jmax[1] {
                for c in 1..=jmax[2] {
                    let j = [a, b, c];
                    let lam: f64 = (0..d)
                        .map(|k| (std::f64::consts::PI * j[k] as f64 / (2.0 * half[k])).powi(2))
                        .sum();
                    all.push((j, lam));
                }
            }
        }
        all.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)));
        all.truncate(m);
        let mut used = [1usize; 3];
        for (j, _) in &all {
            for k in 0..3 {
                used[k] = used[k].max(j[k]);
            }
        }
        Ok(LaplaceBasis {
            center: (min + max) * 0.5,
            half,
            index: all.iter().map(|x| x.0).collect(),
            lambda: all.iter().map(|x| x.1).collect(),
            jmax: used,
        })
    }

    /// Number of functions.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// Always false: a basis has at least one function.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Dimension of the box (2 or 3).
    pub fn dim(&self) -> usize {
        self.half.len()
    }

    /// Eigenvalues λ_j, ascending.
    pub fn lambda(&self) -> &[f64] {
        &self.lambda
    }

    /// Multi-indices (j_x, j_y, j_z; j_z = 1 in 2-D).
    pub fn indices(&self) -> &[[usize; 3]] {
        &self.index
    }

    /// The smallest length-scale the basis resolves, `RESOLUTION / ω_max`.
    pub fn min_length(&self) -> f64 {
        RESOLUTION / self.lambda.last().copied().unwrap_or(1.0).sqrt()
    }

    /// 1-D tables for dimension k at coordinate u (box-centred): normalised
    /// sines and their derivatives for j = 1..=jmax[k].
    fn tables(&self, k: usize, u: f64, sin: &mut Vec<f64>, dsin: &mut Vec<f64>) {
        let l = self.half[k];
        let norm = 1.0 / l.sqrt();
        let w = std::f64::consts::PI / (2.0 * l);
        let theta = w * (u + l);
        let (s1, c1) = theta.sin_cos();
        sin.clear();
        dsin.clear();
        let (mut s, mut c) = (s1, c1);
        for j in 1..=self.jmax[k] {
            sin.push(norm * s);
            dsin.push(norm * w * j as f64 * c);
            // Rotate by θ: (s, c) ← (s c1 + c s1, c c1 − s s1).
            let sn = s * c1 + c * s1;
            c = c * c1 - s * s1;
            s = sn;
        }
    }

    fn coords(&self, p: Vector2<f64>) -> [f64; 3] {
        [p.x - self.center.x, p.y - self.center.y, 0.0]
    }

    /// Values of every function at `p` into `out` (length [`Self::len`]).
    pub fn values(&self, p: Vector2<f64>, out: &mut [f64]) {
        let u = self.coords(p);
        let mut t: [(Vec<f64>, Vec<f64>); 3] = Default::default();
        for k in 0..self.dim() {
            let (s, ds) = &mut t[k];
            self.tables(k, u[k], s, ds);
        }
        for (o, j) in out.iter_mut().zip(&self.index) {
            let mut v = t[0].0[j[0] - 1] * t[1].0[j[1] - 1];
            if self.dim() == 3 {
                v *= t[2].0[j[2] - 1];
            }
            *o = v;
        }
    }

    /// Gradients (∂/∂x, ∂/∂y, ∂/∂z) of every function at `p` (z = 0 in a 3-D
    /// box; ∂/∂z = 0 in 2-D) into three slices of length [`Self::len`].
    pub fn gradients(&self, p: Vector2<f64>, gx: &mut [f64], gy: &mut [f64], gz: &mut [f64]) {
        let u = self.coords(p);
        let mut t: [(Vec<f64>, Vec<f64>); 3] = Default::default();
        for k in 0..self.dim() {
            let (s, ds) = &mut t[k];
            self.tables(k, u[k], s, ds);
        }
        for (i, j) in self.index.iter().enumerate() {
            let (sx, dx) = (t[0].0[j[0] - 1], t[0].1[j[0] - 1]);
            let (sy, dy) = (t[1].0[j[1] - 1], t[1].1[j[1] - 1]);
            let (sz, dz) = if self.dim() == 3 {
                (t[2].0[j[2] - 1], t[2].1[j[2] - 1])
            } else {
                (1.0, 0.0)
            };
            gx[i] = dx * sy * sz;
            gy[i] = sx * dy * sz;
            gz[i] = sx * sy * dz;
        }
    }
}

/// Values, gradients and Hessians of every function of a 2-D basis at a
/// point (what a pose Jacobian of the curl-free model needs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Jet {
    /// φ_j.
    pub value: Vec<f64>,
    /// ∂φ_j/∂x.
    pub dx: Vec<f64>,
    /// ∂φ_j/∂y.
    pub dy: Vec<f64>,
    /// ∂²φ_j/∂x².
    pub dxx: Vec<f64>,
    /// ∂²φ_j/∂x∂y.
    pub dxy: Vec<f64>,
    /// ∂²φ_j/∂y².
    pub dyy: Vec<f64>,
}

impl LaplaceBasis {
    /// The [`Jet`] of a 2-D basis at `p`, into `jet` (resized). With
    /// φ = n sin(j_x u) sin(j_y v), u and v the phase angles:
    /// φ_xx = −(w_x j_x)² φ, φ_yy = −(w_y j_y)² φ, φ_xy = φ_x-factor · φ_y-factor.
    pub fn jet(&self, p: Vector2<f64>, jet: &mut Jet) {
        assert_eq!(self.dim(), 2, "jets of 2-D bases only");
        let u = self.coords(p);
        let (mut sx, mut dsx, mut sy, mut dsy) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        self.tables(0, u[0], &mut sx, &mut dsx);
        self.tables(1, u[1], &mut sy, &mut dsy);
        let wx = std::f64::consts::PI / (2.0 * self.half[0]);
        let wy = std::f64::consts::PI / (2.0 * self.half[1]);
        let m = self.len();
        for v in [
            &mut jet.value,
            &mut jet.dx,
            &mut jet.dy,
            &mut jet.dxx,
            &mut jet.dxy,
            &mut jet.dyy,
        ] {
            v.clear();
            v.reserve(m);
        }
        for j in &self.index {
            let (a, b) = (j[0] - 1, j[1] - 1);
            let phi = sx[a] * sy[b];
            let kx = wx * j[0] as f64;
            let ky = wy * j[1] as f64;
            jet.value.push(phi);
            jet.dx.push(dsx[a] * sy[b]);
            jet.dy.push(sx[a] * dsy[b]);
            jet.dxx.push(-kx * kx * phi);
            jet.dxy.push(dsx[a] * dsy[b]);
            jet.dyy.push(-ky * ky * phi);
        }
    }
}

/// Which Gram matrix [`LaplaceBasis::gram_from_moments`] assembles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramKind {
    /// Σ φ_j φ_j' (value rows).
    Values,
    /// Σ (∂ₓφ_j ∂ₓφ_j' + ∂ᵧφ_j ∂ᵧφ_j') (the x and y gradient rows).
    Gradients,
}

impl LaplaceBasis {
    /// Largest index used per dimension.
    pub fn jmax(&self) -> [usize; 3] {
        self.jmax
    }

    /// The phase angles (w_x (x − c_x + L_x), w_y (y − c_y + L_y)) of `p`,
    /// with w_k = π / 2L_k: φ_j = (L_x L_y)^{−½} sin(j_x u) sin(j_y v).
    pub fn angles(&self, p: Vector2<f64>) -> (f64, f64) {
        let u = self.coords(p);
        let w = |k: usize| std::f64::consts::PI / (2.0 * self.half[k]);
        (w(0) * (u[0] + self.half[0]), w(1) * (u[1] + self.half[1]))
    }

    /// Writes the lower triangle of a 2-D basis's Gram matrix into
    /// `a[off.., off..]` from the cosine moments C(p, q) = Σᵢ cos(p uᵢ)
    /// cos(q vᵢ), p ≤ 2 j_x,max, q ≤ 2 j_y,max. Products of sines and cosines
    /// are sums of cosines of the sum and difference angles, so every entry
    /// is four table look-ups: the pass over the data costs O(n · j_x j_y)
    /// instead of O(n m²).
    pub fn gram_from_moments(
        &self,
        c: &nalgebra::DMatrix<f64>,
        kind: GramKind,
        a: &mut nalgebra::DMatrix<f64>,
        off: usize,
    ) {
        assert_eq!(self.dim(), 2, "moments assemble 2-D bases only");
        let norm2 = 1.0 / (self.half[0] * self.half[1]);
        let wx = std::f64::consts::PI / (2.0 * self.half[0]);
        let wy = std::f64::consts::PI / (2.0 * self.half[1]);
        for (j, jj) in self.index.iter().enumerate() {
            for (i, ii) in self.index.iter().enumerate().skip(j) {
                let (a1, b1, a2, b2) = (ii[0], ii[1], jj[0], jj[1]);
                let (al, be) = (a1.abs_diff(a2), a1 + a2);
                let (ga, de) = (b1.abs_diff(b2), b1 + b2);
                let (cag, cad, cbg, cbd) = (c[(al, ga)], c[(al, de)], c[(be, ga)], c[(be, de)]);
                let v = match kind {
                    GramKind::Values => cag - cad - cbg + cbd,
                    GramKind::Gradients => {
                        let gx = (a1 * a2) as f64 * wx * wx * (cag - cad + cbg - cbd);
                        let gy = (b1 * b2) as f64 * wy * wy * (cag + cad - cbg - cbd);
                        gx + gy
                    }
                };
                a[(off + i, off + j)] = 0.25 * norm2 * v;
            }
        }
    }
}

/// ln S(√λ) of the SE kernel σ² exp(−r²/2ℓ²) in `d` dimensions:
/// S(ω) = σ² (2πℓ²)^{d/2} exp(−ℓ²ω²/2).
pub fn se_log_spectral(sigma: f64, length: f64, d: usize, lambda: f64) -> f64 {
    2.0 * sigma.ln() + 0.5 * d as f64 * (2.0 * std::f64::consts::PI * length * length).ln()
        - 0.5 * length * length * lambda
}

/// The warning for a length-scale the search left on its lower bound, the
/// shortest that `basis` eigenfunctions resolve: maximum likelihood wanted a
/// finer field than the basis can show, and the map may overshoot where
/// there are no readings (σ then climbs to its cap instead).
pub fn length_on_bound(what: &str, length: f64, bound: f64, basis: usize) -> Option<String> {
    (length <= bound * (1.0 + 1e-6)).then(|| {
        format!(
            "{what}: length-scale {length:.3} m is on its lower bound, the finest m = {basis} \
             resolves; more basis functions (--basis) let it go lower"
        )
    })
}
