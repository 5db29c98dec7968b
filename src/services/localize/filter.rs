//! The particle set and its three operations: move every particle by the
//! motion model, weight it (by the likelihood-field laser model, by any
//! per-particle log-likelihood such as the magnetic field's, or both), and
//! resample (systematic, with the KLD-sampling particle count and the
//! optional random-particle recovery). Also the pose estimate: the mean and
//! covariance of the heaviest cluster, as amcl publishes.

use crate::base::noise::NoiseStream;
use crate::base::pose::{Pose2, angle_diff};
use crate::services::localize::bins::{BinTable, kld_limit};
use crate::services::localize::likelihood::{LaserModel, LikelihoodField};
use crate::services::localize::motion::DiffStep;
use crate::world::grid::{OccupancyGrid, is_traversable_value};

/// Settings of the filter proper (a subset of [`crate::services::localize::params::AmclParams`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterConfig {
    /// Fewest particles.
    pub min_particles: usize,
    /// Most particles.
    pub max_particles: usize,
    /// KLD error bound.
    pub kld_err: f64,
    /// KLD normal quantile.
    pub kld_z: f64,
    /// Hit weight of the laser model.
    pub z_hit: f64,
    /// Random weight of the laser model.
    pub z_rand: f64,
    /// Recovery slow rate (0: off).
    pub alpha_slow: f64,
    /// Recovery fast rate (0: off).
    pub alpha_fast: f64,
    /// How beams combine.
    pub laser_model: LaserModel,
}

/// A weighted particle set over a map.
#[derive(Debug, Clone)]
pub struct ParticleFilter {
    config: FilterConfig,
    free: Vec<u32>,
    grid_width: usize,
    grid_origin: (f64, f64),
    resolution: f64,
    poses: Vec<Pose2>,
    weights: Vec<f64>,
    scores: Vec<f64>,
    cell_x: Vec<f32>,
    cell_y: Vec<f32>,
    next: Vec<Pose2>,
    parents: Vec<u32>,
    slots: Vec<u32>,
    cluster_weight: Vec<f64>,
    bins: BinTable,
    rng: NoiseStream,
    w_slow: f64,
    w_fast: f64,
}

/// A pose estimate: the mean and the row-major 3×3 covariance of (x, y, yaw).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gaussian {
    /// Mean pose.
    pub mean: Pose2,
    /// Covariance of (x, y, yaw).
    pub cov: [[f64; 3]; 3],
}

impl ParticleFilter {
    /// An empty filter over `grid` (whose free cells the uniform
    /// initialisation and the recovery draw from), drawing from `rng`.
    pub fn new(config: FilterConfig, grid: &OccupancyGrid, rng: NoiseStream) -> ParticleFilter {
        let free = grid
            .cells()
            .iter()
            .enumerate()
            .filter(|(_, v)| is_traversable_value(**v))
            .map(|(i, _)| i as u32)
            .collect();
        let n = config.max_particles;
        ParticleFilter {
            config,
            free,
            grid_width: grid.width(),
            grid_origin: grid.origin(),
            resolution: grid.resolution(),
            poses: Vec::with_capacity(n),
            weights: Vec::with_capacity(n),
            scores: Vec::with_capacity(n),
            cell_x: Vec::new(),
            cell_y: Vec::new(),
            next: Vec::with_capacity(n),
            parents: Vec::with_capacity(n),
            slots: Vec::with_capacity(n),
            cluster_weight: Vec::with_capacity(n),
            bins: BinTable::new(n),
            rng,
            w_slow: 0.0,
            w_fast: 0.0,
        }
    }

    /// Number of particles now.
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// Whether the set is empty (never after an initialisation).
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// The particles' poses.
    pub fn poses(&self) -> &[Pose2] {
        &self.poses
    }

    /// The particles' weights (summing to one).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// `max_particles` drawn from a Gaussian around `mean` with variances
    /// `var` (x, y, yaw), equally weighted.
    pub fn init_gaussian(&mut self, mean: Pose2, var: [f64; 3]) {
        let n = self.config.max_particles;
        self.poses.clear();
        for _ in 0..n {
            let p = Pose2::new(
                mean.x + self.rng.gaussian(var[0].sqrt()),
                mean.y + self.rng.gaussian(var[1].sqrt()),
                crate::base::pose::wrap_angle(mean.yaw + self.rng.gaussian(var[2].sqrt())),
            );
            self.poses.push(p);
        }
        self.reset_weights();
    }

    /// `max_particles` spread uniformly over the free cells, any heading.
    /// Returns false (and leaves the set alone) when the map has no free cell.
    pub fn init_uniform(&mut self) -> bool {
        if self.free.is_empty() {
            return false;
        }
        self.poses.clear();
        for _ in 0..self.config.max_particles {
            let p = self.random_free_pose();
            self.poses.push(p);
        }
        self.reset_weights();
        true
    }

    /// A new filter with the same settings over the same free cells,
    /// `max_particles` spread uniformly, any heading, drawing from `rng`;
    /// none when the map has no free cell.
    pub fn fresh_uniform(&self, rng: NoiseStream) -> Option<ParticleFilter> {
        let mut fresh = self.clone();
        fresh.rng = rng;
        fresh.init_uniform().then_some(fresh)
    }

    fn reset_weights(&mut self) {
        let w = 1.0 / self.poses.len().max(1) as f64;
        self.weights.clear();
        self.weights.resize(self.poses.len(), w);
        self.w_slow = 0.0;
        self.w_fast = 0.0;
    }

    fn random_free_pose(&mut self) -> Pose2 {
        let k = ((self.rng.uniform() * self.free.len() as f64) as usize).min(self.free.len() - 1);
        let cell = self.free[k] as usize;
        let (cx, cy) = (cell % self.grid_width, cell / self.grid_width);
        let x = self.grid_origin.0 + (cx as f64 + self.rng.uniform()) * self.resolution;
        let y = self.grid_origin.1 + (cy as f64 + self.rng.uniform()) * self.resolution;
        let yaw = (self.rng.uniform() * 2.0 - 1.0) * std::f64::consts::PI;
        Pose2::new(x, y, yaw)
    }

    /// Moves every particle by an independent noisy draw of `step`.
    pub fn apply_motion(&mut self, step: &DiffStep) {
        for p in &mut self.poses {
            step.sample(p, &mut self.rng);
        }
    }

    /// Weights every particle by the likelihood-field model of the beam
    /// endpoints `(xs, ys)` (in `base_footprint`) on `field`, each beam
    /// scoring `pz = z_hit·exp(−d²/2σ²) + z_rand / max_range`: amcl's
    /// `p = 1 + Σ pz³` or the product `Π pz` (see [`LaserModel`]). Normalises
    /// the weights and updates the recovery averages. Returns the scan's
    /// likelihood under the set (`Σ wᵢ·pᵢ`, the quantity the recovery
    /// averages track) and, for the product model, `ln Π pz` of the best
    /// particle (0 for amcl's model).
    pub fn apply_scan(
        &mut self,
        field: &mut LikelihoodField,
        xs: &[f32],
        ys: &[f32],
        max_range: f64,
    ) -> (f64, f64) {
        self.apply_scan_and(field, xs, ys, max_range, &[])
    }

    /// As [`ParticleFilter::apply_scan`], each particle's likelihood also
    /// multiplied by `exp(extra[i])` (another sensor's log-likelihood, e.g.
    /// the magnetic field's; empty for none).
    pub fn apply_scan_and(
        &mut self,
        field: &mut LikelihoodField,
        xs: &[f32],
        ys: &[f32],
        max_range: f64,
        extra: &[f64],
    ) -> (f64, f64) {
        self.score_scan(field, xs, ys, max_range);
        let (w_avg, shift, _) = self.weigh(Some(self.config.laser_model), extra);
        (w_avg, shift)
    }

    /// Weights every particle by `exp(log_likelihood[i])` alone (a filter
    /// without a laser), normalises and updates the recovery averages;
    /// returns the log of the reading's likelihood under the set,
    /// `ln Σ wᵢ·pᵢ` (−∞ when every weight vanished), up to the constant
    /// `log_likelihood` leaves out.
    pub fn apply_log_likelihood(&mut self, log_likelihood: &[f64]) -> f64 {
        self.weigh(None, log_likelihood).2
    }

    /// Each particle's laser score into `self.scores`: `Σ pz³` or `Σ ln pz`.
    fn score_scan(&mut self, field: &mut LikelihoodField, xs: &[f32], ys: &[f32], max_range: f64) {
        let model = self.config.laser_model;
        field.prepare(self.config.z_hit, self.config.z_rand / max_range, model);
        // Endpoints and particles in cell units: a beam costs two multiply-adds
        // per axis, a truncation and a load.
        let k = field.cells_per_metre();
        self.cell_x.clear();
        self.cell_y.clear();
        self.cell_x.extend(xs.iter().map(|x| x * k));
        self.cell_y.extend(ys.iter().map(|y| y * k));
        let field = &*field;
        self.scores.clear();
        for p in &self.poses {
            let (s, c) = p.yaw.sin_cos();
            let (s, c) = (s as f32, c as f32);
            let (pi, pj) = field.to_cells(p.x as f32, p.y as f32);
            // Four running sums, so the loads overlap instead of queueing on one add.
            let mut sum = [0.0f32; 4];
            let (xc, yc) = (self.cell_x.chunks_exact(4), self.cell_y.chunks_exact(4));
            let (xr, yr) = (xc.remainder(), yc.remainder());
            for (x4, y4) in xc.zip(yc) {
                for k in 0..4 {
                    sum[k] +=
                        field.score_cells(pi + c * x4[k] - s * y4[k], pj + s * x4[k] + c * y4[k]);
                }
            }
            for (&ex, &ey) in xr.iter().zip(yr) {
                sum[0] += field.score_cells(pi + c * ex - s * ey, pj + s * ex + c * ey);
            }
            self.scores
                .push(((sum[0] + sum[1]) + (sum[2] + sum[3])) as f64);
        }
    }

    /// Multiplies each weight by its likelihood: the laser's (`1 + sᵢ` for
    /// amcl's model, `exp sᵢ` for the product, from `self.scores`; none
    /// without a laser) times `exp(extra[i])`. Normalises, updates the
    /// recovery averages and returns (`Σ wᵢ·pᵢ`, the log shift applied,
    /// `ln Σ wᵢ·pᵢ`, which cannot underflow).
    fn weigh(&mut self, laser: Option<LaserModel>, extra: &[f64]) -> (f64, f64, f64) {
        let n = self.weights.len();
        let extra_at = |i: usize| extra.get(i).copied().unwrap_or(0.0);
        // Everything that multiplies as exp(·) is shifted by its largest
        // value, so the exponentials cannot underflow all at once.
        let log_part = |i: usize, scores: &[f64]| match laser {
            Some(LaserModel::LikelihoodFieldProduct) => scores[i] + extra_at(i),
            _ => extra_at(i),
        };
        let shift = (0..n)
            .map(|i| log_part(i, &self.scores))
            .fold(f64::MIN, f64::max);
        let shift = if shift.is_finite() { shift } else { 0.0 };
        let mut total = 0.0;
        for i in 0..n {
            let linear = match laser {
                Some(LaserModel::LikelihoodField) => 1.0 + self.scores[i],
                _ => 1.0,
            };
            self.weights[i] *= linear * (log_part(i, &self.scores) - shift).exp();
            total += self.weights[i];
        }
        if !(total > 0.0 && total.is_finite()) {
            self.reset_weights();
            return (0.0, shift, f64::NEG_INFINITY);
        }
        for w in &mut self.weights {
            *w /= total;
        }
        // The recovery averages compare the reading's likelihood under the
        // whole set, Σ wᵢ·pᵢ with the prior weights summing to one
        // (Probabilistic Robotics table 8.3). amcl divides this by the
        // particle count once more, which ties it to the KLD count: a cloud
        // that shrinks from 3000 to 500 particles looks six times likelier.
        // The prior weights are normalised after every update, so the sum is
        // `total`, times the shift taken out.
        let w_avg = if shift == 0.0 {
            total
        } else {
            (total.ln() + shift).exp()
        };
        let blend = |avg: &mut f64, rate: f64| {
            if *avg == 0.0 {
                *avg = w_avg;
            } else {
                *avg += rate * (w_avg - *avg);
            }
        };
        blend(&mut self.w_slow, self.config.alpha_slow);
        blend(&mut self.w_fast, self.config.alpha_fast);
        (w_avg, shift, total.ln() + shift)
    }

    /// Systematic (low-variance) resampling. The count is KLD sampling's
    /// bound for the bins a full `max_particles` systematic draw occupies;
    /// with recovery on, each new particle is a random free-space pose with
    /// probability `max(0, 1 − w_fast / w_slow)`.
    pub fn resample(&mut self) {
        if self.poses.is_empty() {
            return;
        }
        let c = self.config;
        // Bins a full draw would occupy.
        self.bins.clear();
        let offset = self.rng.uniform();
        self.systematic(c.max_particles, offset, |f, i| {
            let p = f.poses[i];
            f.bins.insert(&p);
        });
        let n = kld_limit(
            self.bins.len(),
            c.kld_err,
            c.kld_z,
            c.min_particles,
            c.max_particles,
        );
        let recovery = c.alpha_slow > 0.0 && c.alpha_fast > 0.0 && self.w_slow > 0.0;
        let p_random = if recovery {
            (1.0 - self.w_fast / self.w_slow).max(0.0)
        } else {
            0.0
        };
        self.next.clear();
        self.parents.clear();
        let offset = self.rng.uniform();
        self.systematic(n, offset, |f, i| {
            let p = f.poses[i];
            f.next.push(p);
            f.parents.push(i as u32);
        });
        if p_random > 0.0 && !self.free.is_empty() {
            for k in 0..self.next.len() {
                if self.rng.uniform() < p_random {
                    self.next[k] = self.random_free_pose();
                    self.parents[k] = u32::MAX;
                }
            }
            // As amcl: once particles are injected the averages restart.
            self.w_slow = 0.0;
            self.w_fast = 0.0;
        }
        std::mem::swap(&mut self.poses, &mut self.next);
        let w = 1.0 / self.poses.len() as f64;
        self.weights.clear();
        self.weights.resize(self.poses.len(), w);
    }

    /// The particle each particle of the last resampling was drawn from
    /// (`u32::MAX` for a random one).
    pub fn parents(&self) -> &[u32] {
        &self.parents
    }

    /// Calls `take` with the index of each of `n` systematic draws at comb
    /// offset `u ∈ [0, 1)`.
    fn systematic(&mut self, n: usize, u: f64, mut take: impl FnMut(&mut Self, usize)) {
        let step = 1.0 / n as f64;
        let mut target = u * step;
        let mut i = 0;
        let last = self.weights.len() - 1;
        let mut cumulative = self.weights[0];
        for _ in 0..n {
            while target > cumulative && i < last {
                i += 1;
                cumulative += self.weights[i];
            }
            take(self, i);
            target += step;
        }
    }

    /// The mean and covariance of the heaviest cluster of particles (bins
    /// touching in x, y or yaw), and how many clusters there are.
    pub fn estimate(&mut self) -> (Gaussian, usize) {
        self.bins.clear();
        self.slots.clear();
        for p in &self.poses {
            let slot = self.bins.insert(p);
            self.slots.push(slot);
        }
        let clusters = self.bins.cluster();
        self.cluster_weight.clear();
        self.cluster_weight.resize(clusters, 0.0);
        for (slot, w) in self.slots.iter().zip(&self.weights) {
            self.cluster_weight[self.bins.label(*slot)] += w;
        }
        let best = self
            .cluster_weight
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (i, &w)| if w > b.1 { (i, w) } else { b },
            )
            .0;
        let in_best = |k: usize| self.bins.label(self.slots[k]) == best;
        let (mut sw, mut sx, mut sy, mut ss, mut sc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (k, (p, &w)) in self.poses.iter().zip(&self.weights).enumerate() {
            if in_best(k) {
                sw += w;
                sx += w * p.x;
                sy += w * p.y;
                let (s, c) = p.yaw.sin_cos();
                ss += w * s;
                sc += w * c;
            }
        }
        if sw <= 0.0 {
            return (Gaussian::default(), clusters);
        }
        let mean = Pose2::new(sx / sw, sy / sw, ss.atan2(sc));
        let mut cov = [[0.0; 3]; 3];
        for (k, (p, &w)) in self.poses.iter().zip(&self.weights).enumerate() {
            if in_best(k) {
                let d = [p.x - mean.x, p.y - mean.y, angle_diff(p.yaw, mean.yaw)];
                for (i, row) in cov.iter_mut().enumerate() {
                    for (j, v) in row.iter_mut().enumerate() {
                        *v += w * d[i] * d[j];
                    }
                }
            }
        }
        for row in &mut cov {
            for v in row {
                *v /= sw;
            }
        }
        (Gaussian { mean, cov }, clusters)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::grid::{Cell, FREE, OCCUPIED};

    /// A 4 m square room of 0.1 m cells with a one-cell wall all round.
    fn room() -> OccupancyGrid {
        let mut g = OccupancyGrid::new(40, 40, 0.1, -2.0, -2.0, FREE).unwrap();
        for k in 0..40 {
            for c in [
                Cell::new(k, 0),
                Cell::new(k, 39),
                Cell::new(0, k),
                Cell::new(39, k),
            ] {
                g.set(c, OCCUPIED);
            }
        }
        g
    }

    fn filter(alpha_slow: f64, alpha_fast: f64) -> (ParticleFilter, LikelihoodField) {
        let grid = room();
        let config = FilterConfig {
            min_particles: 200,
            max_particles: 2000,
            kld_err: 0.02,
            kld_z: 0.99,
            z_hit: 0.5,
            z_rand: 0.5,
            alpha_slow,
            alpha_fast,
            laser_model: LaserModel::LikelihoodFieldProduct,
        };
        let field = LikelihoodField::new(&grid, 0.2, 2.0, true);
        (
            ParticleFilter::new(config, &grid, NoiseStream::new(1, "test")),
            field,
        )
    }

    /// Endpoints of a robot at the origin facing +x: the four walls' inner faces.
    const WALLS: ([f32; 4], [f32; 4]) = ([1.9, 0.0, -1.9, 0.0], [0.0, 1.9, 0.0, -1.9]);

    #[test]
    fn the_cloud_shrinks_around_the_pose_the_scan_fits() {
        let (mut f, mut field) = filter(0.0, 0.0);
        f.init_gaussian(Pose2::new(0.2, -0.1, 0.1), [0.09, 0.09, 0.01]);
        for _ in 0..5 {
            f.apply_scan(&mut field, &WALLS.0, &WALLS.1, 3.5);
            f.estimate();
            f.resample();
        }
        f.apply_scan(&mut field, &WALLS.0, &WALLS.1, 3.5);
        let (g, _) = f.estimate();
        assert!(g.mean.x.abs() < 0.05 && g.mean.y.abs() < 0.05, "{g:?}");
        assert!(g.cov[0][0] < 0.09 && g.cov[1][1] < 0.09);
        // A tight cloud needs fewer particles than the start.
        f.resample();
        assert!(f.len() < 2000, "{}", f.len());
    }

    #[test]
    fn recovery_injects_random_particles_when_the_likelihood_drops() {
        let far = |f: &ParticleFilter| f.poses().iter().filter(|p| p.x.hypot(p.y) > 0.8).count();
        for (slow, fast, expect_injection) in [(0.001, 0.1, true), (0.0, 0.0, false)] {
            let (mut f, mut field) = filter(slow, fast);
            f.init_gaussian(Pose2::default(), [0.0004, 0.0004, 0.0001]);
            for _ in 0..5 {
                f.apply_scan(&mut field, &WALLS.0, &WALLS.1, 3.5);
                f.resample();
            }
            assert_eq!(far(&f), 0);
            // Every beam now ends in the middle of the room: nothing fits.
            f.apply_scan(
                &mut field,
                &[0.3, 0.0, -0.3, 0.0],
                &[0.0, 0.3, 0.0, -0.3],
                3.5,
            );
            f.resample();
            assert_eq!(far(&f) > 0, expect_injection, "alpha_slow {slow}");
        }
    }
}
