//! `navtwin run`'s batch: several scenario files loaded with the command
//! line's overrides, run on a pool of workers (`--jobs`), each result in
//! its scenario's place.

use std::path::PathBuf;

use rayon::prelude::*;

use crate::base::error::{Error, Result};
use crate::run::scenario::Scenario;

/// What the command line puts into every scenario of a batch.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overrides {
    /// `--seed`: replaces each scenario's seed.
    pub seed: Option<u64>,
    /// `--duration`: replaces each scenario's duration, simulated seconds
    /// (finite, more than 0).
    pub duration: Option<f64>,
}

impl Overrides {
    /// Puts the overrides into every scenario; fails on a `--duration`
    /// that is not a positive number of seconds (when there is a scenario).
    pub fn apply(&self, scenarios: &mut [Scenario]) -> Result<()> {
        for s in scenarios.iter_mut() {
            if let Some(seed) = self.seed {
                s.seed = seed;
            }
            if let Some(d) = self.duration {
                if !(d.is_finite() && d > 0.0) {
                    return Err(Error::Request(format!(
                        "--duration {d}: simulated seconds, more than 0"
                    )));
                }
                s.duration = d;
            }
        }
        Ok(())
    }
}

/// Loads every scenario file (the first that fails is the error), then
/// applies `overrides` to them all.
pub fn load(paths: &[PathBuf], overrides: &Overrides) -> Result<Vec<Scenario>> {
    let mut loaded = paths
        .iter()
        .map(|p| Scenario::load(p))
        .collect::<Result<Vec<_>>>()?;
    overrides.apply(&mut loaded)?;
    Ok(loaded)
}

/// Fails when a batch of more than one scenario asks for an output that
/// belongs to one run (`single_outputs`: any of the report, logs, figure,
/// recording, viewer, recorded inputs or bag was given).
pub fn check_single_outputs(runs: usize, single_outputs: bool) -> Result<()> {
    if runs > 1 && single_outputs {
        return Err(Error::Request(
            "--report, --log, --png, --rrd, --spawn, --connect, --inputs and --mcap take one scenario at a time"
                .into(),
        ));
    }
    Ok(())
}

/// Runs `body` on every item on a pool of `jobs` worker threads; the
/// results come back in the items' order, each run's failure its own.
/// Fails only when the pool cannot be made.
pub fn run_all<S, T, F>(items: &[S], jobs: usize, body: F) -> Result<Vec<Result<T>>>
where
    S: Sync,
    T: Send,
    F: Fn(&S) -> Result<T> + Sync + Send,
{
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::Request(format!("--jobs {jobs}: {e}")))?;
    Ok(pool.install(|| items.par_iter().map(&body).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENARIO: &str = "scenarios/station_to_kitchen.toml";

    #[test]
    fn overrides_replace_seed_and_duration() {
        let loaded = load(
            &[SCENARIO.into(), SCENARIO.into()],
            &Overrides {
                seed: Some(7),
                duration: Some(2.5),
            },
        )
        .unwrap();
        assert_eq!(loaded.len(), 2);
        for s in &loaded {
            assert_eq!((s.seed, s.duration), (7, 2.5));
        }
    }

    #[test]
    fn no_overrides_keep_the_files() {
        let plain = Scenario::load(SCENARIO.as_ref()).unwrap();
        let loaded = load(&[SCENARIO.into()], &Overrides::default()).unwrap();
        assert_eq!(
            (loaded[0].seed, loaded[0].duration),
            (plain.seed, plain.duration)
        );
    }

    #[test]
    fn a_duration_must_be_positive_seconds() {
        for (d, text) in [
            (0.0, "0"),
            (-1.0, "-1"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
        ] {
            let overrides = Overrides {
                seed: None,
                duration: Some(d),
            };
            let e = load(&[SCENARIO.into()], &overrides).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("--duration {text}: simulated seconds, more than 0")
            );
        }
    }

    #[test]
    fn a_missing_file_fails_before_the_duration_is_looked_at() {
        let overrides = Overrides {
            seed: None,
            duration: Some(-1.0),
        };
        let e = load(&[SCENARIO.into(), "no/such.toml".into()], &overrides).unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
    }

    #[test]
    fn single_run_outputs_take_one_scenario() {
        check_single_outputs(1, true).unwrap();
        check_single_outputs(3, false).unwrap();
        assert_eq!(
            check_single_outputs(2, true).unwrap_err().to_string(),
            "--report, --log, --png, --rrd, --spawn, --connect, --inputs and --mcap take one scenario at a time"
        );
    }

    #[test]
    fn results_come_back_in_order_each_its_own() {
        let items: Vec<i32> = (0..20).collect();
        let out = run_all(&items, 3, |&i| {
            if i % 5 == 0 {
                Err(Error::Request(format!("{i}")))
            } else {
                Ok(i * 2)
            }
        })
        .unwrap();
        for (i, r) in out.into_iter().enumerate() {
            match r {
                Ok(v) => assert_eq!(v, 2 * i as i32),
                Err(e) => assert_eq!(e.to_string(), i.to_string()),
            }
        }
    }
}
