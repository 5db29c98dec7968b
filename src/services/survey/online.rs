//! Online mapping: the mission feeds each complete reading (estimated
//! sensor position, map-frame field, µT) into a streaming reduced-rank model
//! as it arrives, one per `spacing` metres of path ([`ReadingThinner`];
//! O(m) to O(m²) per reading, nothing else kept), and solves every `solve_every` simulated seconds (O(m³); with fixed hyperparameters
//! no search), so a current map exists at any time. In thesis mode (x/y
//! kept only at heading 0) the reduced-rank map learns z from every reading
//! in a second model, as `magmap`'s per-axis models do; the curl-free model
//! couples the axes, so it learns from the complete readings only.

use std::time::Instant;

use nalgebra::{Vector2, Vector3};
use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::services::magmap::curlfree::{CurlFreeGp, CurlFreeOptions, CurlParams};
use crate::services::magmap::kernel::SeParams;
use crate::services::magmap::readings::SurveyReading;
use crate::services::magmap::reduced::{ReducedOptions, ReducedRankGp};
use crate::services::magmap::thin::ReadingThinner;
use crate::services::magmap::{
    CellPrediction, FieldModel, FitReport, Prediction, Sample, StreamingModel,
};
use crate::services::survey::spec::{MappingSpec, OnlineModel};
use crate::world::World;
use crate::world::planning_grid::free_cells;

/// Default length-scale, m (both models). Maximum likelihood on a
/// lawnmower survey of the apartment drives ℓ onto the basis's resolution
/// (0.23 m at m = 400, 0.15 m at m = 1000: the along-track collapse of the
/// reference notes §2.8), and the map then rings between lanes; 0.3 m is
/// the Aalto robot data's fitted scale (notes §4.3) and scored best on the
/// apartment's true field.
pub const DEFAULT_LENGTH: f64 = 0.3;
/// Default noise σ, µT (both models): the RM3100's 15 nT plus the pose
/// error's share of the along-track field change (maximum likelihood: 0.2–0.3).
pub const DEFAULT_SIGMA_NOISE: f64 = 0.3;
/// Default SE σ per axis, µT (reduced-rank; maximum likelihood: 8–12).
pub const DEFAULT_SIGMA_SE: f64 = 8.0;
/// Default σ of each axis's constant, µT (reduced-rank): the model centres
/// each axis on its mean first, so this is the residual constant.
pub const DEFAULT_SIGMA_CONST: f64 = 1.0;
/// Default σ of the constant field, µT (curl-free; centred as above).
pub const DEFAULT_SIGMA_LIN: f64 = 1.0;
/// Default σ of the potential, µT·m (curl-free): σ_SE · ℓ, so each axis
/// has about the reduced-rank model's spread.
pub const DEFAULT_SIGMA_F: f64 = 2.4;

fn online_error(e: crate::services::magmap::MagmapError) -> Error {
    Error::Request(format!("online map: {e}"))
}

/// The online models: one for every axis and, in thesis mode (reduced-rank
/// only), a second whose z learns from every reading.
struct OnlineModels {
    all: Box<dyn StreamingModel>,
    z: Option<ReducedRankGp>,
}

impl FieldModel for OnlineModels {
    fn name(&self) -> &'static str {
        self.all.name()
    }

    fn predict(&self, points: &[Vector2<f64>]) -> Prediction {
        let mut p = self.all.predict(points);
        if let Some(z) = self.z.as_ref().filter(|z| z.count() > 0) {
            let q = z.predict(points);
            for (i, (m, v)) in q.mean.iter().zip(&q.variance).enumerate() {
                p.mean[i].z = m.z;
                p.variance[i].z = v.z;
            }
        }
        p
    }

    fn hyperparameters(&self) -> Vec<(String, f64)> {
        let mut v = self.all.hyperparameters();
        if let Some(z) = &self.z {
            let is_z = |k: &String| k.starts_with("z.");
            v.retain(|(k, _)| !is_z(k));
            v.extend(z.hyperparameters().into_iter().filter(|(k, _)| is_z(k)));
        }
        v
    }

    fn report(&self) -> &FitReport {
        self.all.report()
    }
}

/// The streaming model, the time of its next solve and its bookkeeping.
pub struct OnlineMap {
    models: OnlineModels,
    spec: MappingSpec,
    /// One thinning rule per source (robot): each thins its own path.
    thinners: Vec<ReadingThinner>,
    thinned_out: usize,
    next_solve: f64,
    unsolved: usize,
    version: u64,
    solve_seconds: Vec<f64>,
}

/// What the report says of the online map.
#[derive(Debug, Clone, Serialize)]
pub struct MappingReport {
    /// The model.
    pub model: &'static str,
    /// Eigenfunctions m.
    pub basis: usize,
    /// Readings fed to the model.
    pub readings: usize,
    /// Readings the separate z model learned from (thesis mode, reduced-rank).
    pub z_readings: Option<usize>,
    /// Complete readings not fed: closer than `spacing` along the path to
    /// the last one fed.
    pub thinned_out: usize,
    /// Solves made (the map's version).
    pub solves: u64,
    /// Whether the hyperparameters were re-optimised at each solve.
    pub optimised: bool,
    /// The hyperparameters of the final map.
    pub hyperparameters: Vec<(String, f64)>,
    /// Free 0.05 m cells of the world the map was scored on.
    pub cells: usize,
    /// MSE of the final map's mean against the true field there, per axis,
    /// µT² (null when there is no true field, or no solve yet).
    #[serde(serialize_with = "crate::base::serde_fields::unknown_as_null")]
    pub mse_ut2: [f64; 3],
    /// Variance of the true field over those cells per axis, µT² (the MSE
    /// of a map that knows only the mean; null without a true field).
    #[serde(serialize_with = "crate::base::serde_fields::unknown_as_null")]
    pub field_variance_ut2: [f64; 3],
    /// Numerical warnings of the last solve.
    pub warnings: Vec<String>,
}

impl OnlineMap {
    /// An empty map over `world`'s box; `thesis_mode`: the readings keep
    /// x/y only at heading 0 (the reduced-rank map then learns z from all).
    pub fn new(spec: &MappingSpec, world: &World, thesis_mode: bool) -> Result<OnlineMap> {
        let b = &world.bounds;
        let (lo, hi) = (
            Vector2::new(b.min_x, b.min_y),
            Vector2::new(b.max_x, b.max_y),
        );
        let length = spec.length.unwrap_or(DEFAULT_LENGTH);
        let sigma_noise = spec.sigma_noise.unwrap_or(DEFAULT_SIGMA_NOISE);
        let bad =
            |e: crate::services::magmap::MagmapError| Error::Request(format!("[mapping]: {e}"));
        let mut z = None;
        let model: Box<dyn StreamingModel> = match spec.model {
            OnlineModel::ReducedRank => {
                let p = SeParams {
                    sigma_se: spec.sigma_se.unwrap_or(DEFAULT_SIGMA_SE),
                    length,
                    sigma_const: spec.sigma_const.unwrap_or(DEFAULT_SIGMA_CONST),
                    sigma_noise,
                };
                let opt = ReducedOptions {
                    basis: spec.basis,
                    fixed: (!spec.optimise).then_some([p; 3]),
                    ..ReducedOptions::default()
                };
                if thesis_mode {
                    z = Some(ReducedRankGp::new(lo, hi, &opt).map_err(bad)?);
                }
                Box::new(ReducedRankGp::new(lo, hi, &opt).map_err(bad)?)
            }
            OnlineModel::CurlFree => {
                let opt = CurlFreeOptions {
                    basis: spec.basis,
                    fixed: (!spec.optimise).then_some(CurlParams {
                        sigma_lin: spec.sigma_lin.unwrap_or(DEFAULT_SIGMA_LIN),
                        sigma_f: spec.sigma_f.unwrap_or(DEFAULT_SIGMA_F),
                        length,
                        sigma_noise,
                    }),
                    ..CurlFreeOptions::default()
                };
                Box::new(CurlFreeGp::new(lo, hi, &opt).map_err(bad)?)
            }
        };
        Ok(OnlineMap {
            models: OnlineModels { all: model, z },
            spec: spec.clone(),
            thinners: Vec::new(),
            thinned_out: 0,
            next_solve: spec.solve_every,
            unsolved: 0,
            version: 0,
            solve_seconds: Vec::new(),
        })
    }

    /// Feeds one reading of robot `source` (0 for a lone robot) as the
    /// thinning rule keeps it on that robot's own path (the same rule as
    /// `magmap`'s): to the map if all three components are kept, and its z
    /// to the z model if there is one.
    pub fn add(&mut self, source: usize, reading: &SurveyReading) -> Result<()> {
        if self.thinners.len() <= source {
            let spacing = self.spec.spacing;
            self.thinners
                .resize_with(source + 1, || ReadingThinner::new(spacing));
        }
        let kept = self.thinners[source].keep(reading);
        let sample = kept.as_ref().and_then(SurveyReading::sample);
        if reading.field().is_some() && sample.is_none() {
            self.thinned_out += 1;
        }
        if let (Some(z), Some(k)) = (self.models.z.as_mut(), &kept) {
            let z_only = Sample {
                position: k.sensor,
                field: Vector3::repeat(k.bz),
            };
            z.accumulate(&[z_only]).map_err(online_error)?;
            self.unsolved += 1;
        }
        if let Some(sample) = sample {
            self.models
                .all
                .accumulate(&[sample])
                .map_err(online_error)?;
            self.unsolved += 1;
        }
        Ok(())
    }

    /// Solves when `now` (s) has reached the next solve time; returns whether it did.
    pub fn tick(&mut self, now: f64) -> Result<bool> {
        if now + 1e-9 < self.next_solve {
            return Ok(false);
        }
        while self.next_solve <= now + 1e-9 {
            self.next_solve += self.spec.solve_every;
        }
        self.solve()
    }

    /// Solves now if readings came since the last solve; returns whether it did.
    pub fn solve(&mut self) -> Result<bool> {
        if self.unsolved == 0 {
            return Ok(false);
        }
        let t0 = Instant::now();
        if self.models.all.count() > 0 {
            self.models.all.solve().map_err(online_error)?;
        }
        if let Some(z) = self.models.z.as_mut().filter(|z| z.count() > 0) {
            z.solve().map_err(online_error)?;
        }
        self.solve_seconds.push(t0.elapsed().as_secs_f64());
        self.unsolved = 0;
        self.version += 1;
        Ok(true)
    }

    /// The current map and its version (solves so far), once there is one.
    pub fn current(&self) -> Option<(&dyn FieldModel, u64)> {
        (self.version > 0).then_some((&self.models as &dyn FieldModel, self.version))
    }

    /// Readings fed so far (complete ones: the z model's are in the report).
    pub fn count(&self) -> usize {
        self.models.all.count()
    }

    /// Wall seconds of each solve so far (not deterministic: for timing only).
    pub fn solve_seconds(&self) -> &[f64] {
        &self.solve_seconds
    }

    /// Numerical warnings of the last solve; of the z model (whose x, y
    /// are copies of z) only those of its z axis.
    fn warnings(&self) -> Vec<String> {
        let mut w = self.models.all.report().warnings.clone();
        if let Some(z) = &self.models.z {
            w.extend(
                z.report()
                    .warnings
                    .iter()
                    .filter(|m| m.starts_with("axis z"))
                    .map(|m| format!("z model: {m}")),
            );
        }
        w
    }

    /// What the report says of the map, and its prediction on `world`'s
    /// free cells (none before the first solve) for the evaluation to score
    /// against the true field; the scores are left unknown (null) here.
    pub fn report(&self, world: &World) -> Result<(MappingReport, CellPrediction)> {
        let (cells, _) = free_cells(world)?;
        let field: &dyn FieldModel = &self.models;
        let prediction = (self.version > 0).then(|| field.predict(&cells));
        let report = MappingReport {
            model: self.spec.model.name(),
            basis: self.spec.basis,
            readings: self.count(),
            z_readings: self.models.z.as_ref().map(|z| z.count()),
            thinned_out: self.thinned_out,
            solves: self.version,
            optimised: self.spec.optimise,
            hyperparameters: field.hyperparameters(),
            cells: cells.len(),
            mse_ut2: [f64::NAN; 3],
            field_variance_ut2: [f64::NAN; 3],
            warnings: self.warnings(),
        };
        Ok((report, CellPrediction { cells, prediction }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::pose::Pose2;

    #[test]
    fn each_robot_is_thinned_along_its_own_path() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/empty_6x6.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let world = crate::world::file::from_toml_str(&text, &path).unwrap();
        let spec: MappingSpec = toml::from_str("model = \"reduced-rank\"\nbasis = 16").unwrap();
        let mut map = OnlineMap::new(&spec, &world, false).unwrap();
        let reading = |x: f64, y: f64| SurveyReading {
            time: 0.0,
            pose: Pose2::new(x, y, 0.0),
            sensor: Vector2::new(x, y),
            bx: Some(1.0),
            by: Some(2.0),
            bz: 3.0,
            truth: None,
            odom: None,
        };
        // Two robots a metre apart, their readings interleaved, each driving
        // 1 m at a reading per centimetre: each keeps about one per 5 cm of
        // its own path (thinned as one path, every reading would be kept).
        for k in 0..100 {
            let x = k as f64 * 0.01;
            map.add(0, &reading(x, 0.0)).unwrap();
            map.add(1, &reading(x, 1.0)).unwrap();
        }
        let kept = map.count();
        assert!((2 * 16..=2 * 20).contains(&kept), "{kept} kept");
        assert_eq!(map.thinned_out, 200 - kept);
    }
}
