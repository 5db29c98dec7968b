//! Which slice of a sweep this process runs: `--shard K/N`, or taken from a
//! Slurm job array (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`,
//! `SLURM_ARRAY_TASK_MIN`) or a Kubernetes Indexed Job
//! (`JOB_COMPLETION_INDEX` with `--shards N`). Run `i` belongs to shard
//! `i mod N + 1`, so every shard gets a spread of the product.

use crate::base::error::{Error, Result};

/// One slice: shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N`.
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || Error::Request(format!("--shard {s}: expected K/N with 1 ≤ K ≤ N"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { index: k, count: n })
    }

    /// The shard from the environment of a Slurm array or an Indexed Job;
    /// `shards` gives the count for an Indexed Job.
    pub fn from_env(
        env: impl Fn(&str) -> Option<String>,
        shards: Option<usize>,
    ) -> Result<Option<Shard>> {
        let num = |name: &str| -> Result<Option<usize>> {
            env(name)
                .map(|v| {
                    v.trim()
                        .parse::<usize>()
                        .map_err(|_| Error::Request(format!("{name}={v} is not a number")))
                })
                .transpose()
        };
        if let (Some(id), Some(count)) =
            (num("SLURM_ARRAY_TASK_ID")?, num("SLURM_ARRAY_TASK_COUNT")?)
        {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| {
                Error::Request("SLURM_ARRAY_TASK_ID below SLURM_ARRAY_TASK_MIN".into())
            })? + 1;
            return Shard::parse(&format!("{index}/{count}")).map(Some);
        }
        if let Some(i) = num("JOB_COMPLETION_INDEX")? {
            let count = shards.ok_or_else(|| {
                Error::Request(
                    "JOB_COMPLETION_INDEX is set: give the job's completions as --shards N".into(),
                )
            })?;
            return Shard::parse(&format!("{}/{count}", i + 1)).map(Some);
        }
        Ok(None)
    }

    /// Whether run `index` is this shard's.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count + 1 == self.index
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        let shards: Vec<Shard> = (1..=3).map(|k| Shard { index: k, count: 3 }).collect();
        for run in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.owns(run)).count(), 1);
        }
        assert!(
            Shard::parse("0/2").is_err()
                && Shard::parse("3/2").is_err()
                && Shard::parse("x").is_err()
        );
    }

    #[test]
    fn slurm_and_indexed_jobs_are_read() {
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("5".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("3".to_string()),
            _ => None,
        };
        assert_eq!(
            Shard::from_env(slurm, None).unwrap(),
            Some(Shard { index: 3, count: 4 })
        );
        let k8s = |k: &str| (k == "JOB_COMPLETION_INDEX").then(|| "0".to_string());
        assert_eq!(
            Shard::from_env(k8s, Some(2)).unwrap(),
            Some(Shard { index: 1, count: 2 })
        );
        assert!(Shard::from_env(k8s, None).is_err());
        assert_eq!(Shard::from_env(|_| None, None).unwrap(), None);
    }
}
