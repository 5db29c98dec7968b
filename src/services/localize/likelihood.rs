//! The likelihood field of the laser model: for every map cell, the Gaussian
//! term `exp(−d²/2σ²)` of the distance `d` to the nearest occupied cell
//! (capped at `laser_likelihood_max_dist`), precomputed once as a flat `f32`
//! array so a beam costs one lookup.

use crate::world::grid::{OCCUPIED_THRESHOLD, OccupancyGrid};

/// The precomputed field over one occupancy grid.
#[derive(Debug, Clone)]
pub struct LikelihoodField {
    width: usize,
    height: usize,
    inv_resolution: f32,
    origin: [f32; 2],
    hit: Vec<f32>,
    outside: f32,
    distance: Vec<f32>,
    score: Vec<f32>,
    score_outside: f32,
    prepared: Option<(f32, f32, LaserModel)>,
}

/// How the beams of a scan combine into a particle's weight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LaserModel {
    /// amcl's `likelihood_field`: `p = 1 + Σ pz³`, a deliberately weak
    /// combination that tolerates map errors but converges slowly.
    LikelihoodField,
    /// The textbook likelihood field (Probabilistic Robotics table 6.3):
    /// `p = Π pz`, the beams taken as independent. Much sharper; right when
    /// the map is accurate, as a map rasterised from the world is.
    #[default]
    LikelihoodFieldProduct,
}

impl LikelihoodField {
    /// The field of `grid` for a hit σ of `sigma_hit` m, distances capped at
    /// `max_dist` m. With `surface_at_edge`, distances are measured to an
    /// occupied cell's edge (centre distance less half a cell) rather than
    /// its centre.
    pub fn new(grid: &OccupancyGrid, sigma_hit: f64, max_dist: f64, surface_at_edge: bool) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let res = grid.resolution();
        let occupied: Vec<bool> = grid
            .cells()
            .iter()
            .map(|&v| v >= OCCUPIED_THRESHOLD)
            .collect();
        let d2 = squared_distance_transform(&occupied, w, h);
        let shift = if surface_at_edge { 0.5 * res } else { 0.0 };
        let distance: Vec<f32> = d2
            .iter()
            .map(|&c| {
                if c == 0.0 {
                    0.0
                } else {
                    ((c.sqrt() * res - shift).max(0.0)).min(max_dist) as f32
                }
            })
            .collect();
        let gauss = |d: f64| (-(d * d) / (2.0 * sigma_hit * sigma_hit)).exp() as f32;
        let hit = distance.iter().map(|&d| gauss(d as f64)).collect();
        let (ox, oy) = grid.origin();
        LikelihoodField {
            width: w,
            height: h,
            inv_resolution: (1.0 / res) as f32,
            origin: [ox as f32, oy as f32],
            hit,
            outside: gauss(max_dist),
            distance,
            score: Vec::new(),
            score_outside: 0.0,
            prepared: None,
        }
    }

    /// Precomputes each cell's beam score for the mixture
    /// `pz = z_hit·hit + z_rand_density`: `pz³` for amcl's model, `ln pz`
    /// for the product model. Does nothing when already prepared for these.
    pub fn prepare(&mut self, z_hit: f64, z_rand_density: f64, model: LaserModel) {
        let key = (z_hit as f32, z_rand_density as f32, model);
        if self.prepared == Some(key) {
            return;
        }
        let (zh, zr) = (key.0, key.1);
        let f = |g: f32| {
            let pz = zh * g + zr;
            match model {
                LaserModel::LikelihoodField => pz * pz * pz,
                LaserModel::LikelihoodFieldProduct => pz.max(1e-9).ln(),
            }
        };
        self.score.clear();
        self.score.extend(self.hit.iter().map(|&g| f(g)));
        self.score_outside = f(self.outside);
        self.prepared = Some(key);
    }

    /// The column and row of a map-frame point, without a call to `floor`:
    /// shifted by one cell so truncation floors, then back, so any point left
    /// of or below the map wraps to a huge index and fails one comparison.
    #[inline(always)]
    fn cell(&self, x: f32, y: f32) -> (usize, usize) {
        let i = ((x - self.origin[0]) * self.inv_resolution + 1.0) as i32 - 1;
        let j = ((y - self.origin[1]) * self.inv_resolution + 1.0) as i32 - 1;
        (i as u32 as usize, j as u32 as usize)
    }

    /// A map-frame point in shifted cell units, for [`LikelihoodField::score_cells`]:
    /// column and row plus one.
    #[inline(always)]
    pub fn to_cells(&self, x: f32, y: f32) -> (f32, f32) {
        (
            (x - self.origin[0]) * self.inv_resolution + 1.0,
            (y - self.origin[1]) * self.inv_resolution + 1.0,
        )
    }

    /// Cells per metre.
    pub fn cells_per_metre(&self) -> f32 {
        self.inv_resolution
    }

    /// The prepared beam score at a point in shifted cell units (see
    /// [`LikelihoodField::to_cells`]): the inner loop of the laser model.
    #[inline(always)]
    pub fn score_cells(&self, ci: f32, cj: f32) -> f32 {
        let i = (ci as i32 - 1) as u32 as usize;
        let j = (cj as i32 - 1) as u32 as usize;
        if i < self.width && j < self.height {
            self.score[j * self.width + i]
        } else {
            self.score_outside
        }
    }

    /// The prepared beam score at a map-frame point (see [`LikelihoodField::prepare`]).
    #[inline(always)]
    pub fn score(&self, x: f32, y: f32) -> f32 {
        let (i, j) = self.cell(x, y);
        if i < self.width && j < self.height {
            self.score[j * self.width + i]
        } else {
            self.score_outside
        }
    }

    /// The Gaussian hit term `exp(−d²/2σ²)` at a map-frame point (that of
    /// `max_dist` outside the map).
    pub fn hit(&self, x: f32, y: f32) -> f32 {
        let (i, j) = self.cell(x, y);
        if i < self.width && j < self.height {
            self.hit[j * self.width + i]
        } else {
            self.outside
        }
    }

    /// Distance to the nearest obstacle at a map-frame point, m (capped; `None` outside).
    pub fn distance(&self, x: f64, y: f64) -> Option<f64> {
        let fx = ((x - self.origin[0] as f64) * self.inv_resolution as f64).floor();
        let fy = ((y - self.origin[1] as f64) * self.inv_resolution as f64).floor();
        if fx < 0.0 || fy < 0.0 || fx >= self.width as f64 || fy >= self.height as f64 {
            return None;
        }
        Some(self.distance[fy as usize * self.width + fx as usize] as f64)
    }
}

/// Exact squared Euclidean distance (in cells) from each cell to the nearest
/// `true` cell, by the two-pass lower-envelope method of Felzenszwalb and
/// Huttenlocher. Cells with no `true` cell anywhere get `f64::INFINITY`.
fn squared_distance_transform(occupied: &[bool], w: usize, h: usize) -> Vec<f64> {
    let mut grid: Vec<f64> = occupied
        .iter()
        .map(|&o| if o { 0.0 } else { f64::INFINITY })
        .collect();
    let n = w.max(h);
    let mut f = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0; n + 1];
    for y in 0..h {
        f[..w].copy_from_slice(&grid[y * w..(y + 1) * w]);
        edt_1d(&f[..w], &mut out[..w], &mut v, &mut z);
        grid[y * w..(y + 1) * w].copy_from_slice(&out[..w]);
    }
    for x in 0..w {
        for y in 0..h {
            f[y] = grid[y * w + x];
        }
        edt_1d(&f[..h], &mut out[..h], &mut v, &mut z);
        for y in 0..h {
            grid[y * w + x] = out[y];
        }
    }
    grid
}

/// Where the parabolas rooted at `p` and `q` (`p < q`) cross.
fn intersection(f: &[f64], p: usize, q: usize) -> f64 {
    let (pf, qf) = (p as f64, q as f64);
    ((f[q] + qf * qf) - (f[p] + pf * pf)) / (2.0 * qf - 2.0 * pf)
}

/// One dimension of the distance transform: `d[q] = min_p (q − p)² + f[p]`.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let Some(first) = f.iter().position(|x| x.is_finite()) else {
        d.fill(f64::INFINITY);
        return;
    };
    let mut k = 0;
    v[0] = first;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in first + 1..n {
        if !f[q].is_finite() {
            continue;
        }
        // z[0] is −∞, so the envelope never empties.
        let mut s = intersection(f, v[k], q);
        while s <= z[k] {
            k -= 1;
            s = intersection(f, v[k], q);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    let mut k = 0;
    for (q, dq) in d.iter_mut().enumerate() {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let p = v[k] as f64;
        *dq = (qf - p) * (qf - p) + f[v[k]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::grid::{Cell, FREE, OCCUPIED};

    #[test]
    fn distance_transform_matches_brute_force() {
        let (w, h) = (13, 9);
        let occ: Vec<bool> = (0..w * h).map(|i| (i * 7919) % 17 == 3).collect();
        let d = squared_distance_transform(&occ, w, h);
        for y in 0..h {
            for x in 0..w {
                let mut best = f64::INFINITY;
                for yy in 0..h {
                    for xx in 0..w {
                        if occ[yy * w + xx] {
                            let dd =
                                ((x as f64 - xx as f64).powi(2)) + (y as f64 - yy as f64).powi(2);
                            best = best.min(dd);
                        }
                    }
                }
                assert_eq!(d[y * w + x], best, "cell ({x}, {y})");
            }
        }
    }

    #[test]
    fn field_peaks_on_the_wall_and_caps_far_away() {
        let mut g = OccupancyGrid::new(40, 10, 0.05, 0.0, 0.0, FREE).unwrap();
        for y in 0..10 {
            g.set(Cell::new(0, y), OCCUPIED);
        }
        let f = LikelihoodField::new(&g, 0.2, 1.0, false);
        assert_eq!(f.hit(0.02, 0.2), 1.0);
        assert!((f.distance(1.025, 0.2).unwrap() - 1.0).abs() < 1e-6);
        assert!((f.distance(0.525, 0.2).unwrap() - 0.5).abs() < 1e-6);
        assert_eq!(f.hit(-5.0, 0.0), f.hit(1.9, 0.2));
        assert_eq!(
            f.hit(-0.01, 0.2),
            f.hit(1.9, 0.2),
            "just outside is outside"
        );
        let edge = LikelihoodField::new(&g, 0.2, 1.0, true);
        assert!((edge.distance(0.525, 0.2).unwrap() - 0.475).abs() < 1e-6);
    }
}
