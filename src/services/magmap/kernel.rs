//! Hyperparameters of the squared-exponential (SE) + constant kernel with
//! Gaussian noise, their log-space bounds and deterministic start points.

/// σ_SE, ℓ, σ_const, σ_noise: k(x, x') = σ_SE² exp(−|x − x'|² / 2ℓ²) +
/// σ_const², plus σ_noise² on the diagonal. Field units µT, lengths metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeParams {
    /// Signal standard deviation of the SE part, µT.
    pub sigma_se: f64,
    /// Length-scale, metres.
    pub length: f64,
    /// Standard deviation of the constant (bias) part, µT.
    pub sigma_const: f64,
    /// Noise standard deviation, µT.
    pub sigma_noise: f64,
}

impl SeParams {
    /// The parameters as log values, in the order of the struct.
    pub fn to_log(&self) -> [f64; 4] {
        [
            self.sigma_se.ln(),
            self.length.ln(),
            self.sigma_const.ln(),
            self.sigma_noise.ln(),
        ]
    }

    /// The inverse of [`SeParams::to_log`].
    pub fn from_log(t: &[f64]) -> SeParams {
        SeParams {
            sigma_se: t[0].exp(),
            length: t[1].exp(),
            sigma_const: t[2].exp(),
            sigma_noise: t[3].exp(),
        }
    }

    /// Named values with a prefix such as `"x."`.
    pub fn named(&self, prefix: &str) -> Vec<(String, f64)> {
        vec![
            (format!("{prefix}sigma_se"), self.sigma_se),
            (format!("{prefix}length"), self.length),
            (format!("{prefix}sigma_const"), self.sigma_const),
            (format!("{prefix}sigma_noise"), self.sigma_noise),
        ]
    }
}

/// Box bounds on the hyperparameters (natural units; applied in log space).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeBounds {
    /// Smallest and largest length-scale, metres. The lower bound keeps ℓ
    /// from collapsing onto the sample spacing of dense path data.
    pub length: (f64, f64),
    /// Smallest and largest σ_SE, µT.
    pub sigma_se: (f64, f64),
    /// Smallest and largest σ_const, µT.
    pub sigma_const: (f64, f64),
    /// Smallest and largest σ_noise, µT (a floor keeps the Cholesky sound).
    pub sigma_noise: (f64, f64),
}

impl Default for SeBounds {
    fn default() -> Self {
        SeBounds {
            length: (0.1, 5.0),
            sigma_se: (1e-3, 1e3),
            sigma_const: (1e-4, 1e3),
            sigma_noise: (1e-3, 1e2),
        }
    }
}

impl SeBounds {
    /// Lower and upper log bounds in the order of [`SeParams::to_log`].
    pub fn log_box(&self) -> ([f64; 4], [f64; 4]) {
        let b = [
            self.sigma_se,
            self.length,
            self.sigma_const,
            self.sigma_noise,
        ];
        (b.map(|(lo, _)| lo.ln()), b.map(|(_, hi)| hi.ln()))
    }

    /// `restarts` deterministic start points for data of standard deviation
    /// `std`: length-scales spread geometrically over the bounds, σ_SE = std,
    /// σ_const = std / 10, σ_noise = std / 10, each clamped into the box.
    pub fn starts(&self, std: f64, restarts: usize) -> Vec<SeParams> {
        let std = if std.is_finite() && std > 0.0 {
            std
        } else {
            1.0
        };
        let k = restarts.max(1);
        let (lo, hi) = self.length;
        (0..k)
            .map(|i| {
                let f = (i as f64 + 0.5) / k as f64;
                let clamp = |v: f64, (a, b): (f64, f64)| v.clamp(a, b);
                SeParams {
                    sigma_se: clamp(std, self.sigma_se),
                    length: lo * (hi / lo).powf(f),
                    sigma_const: clamp(0.1 * std, self.sigma_const),
                    sigma_noise: clamp(0.1 * std, self.sigma_noise),
                }
            })
            .collect()
    }
}
