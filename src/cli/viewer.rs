//! The Rerun flags every running command shares (`--rrd`, `--spawn`,
//! `--connect`), and what they do. Rerun is the `viewer` cargo feature, on
//! by default: a build without it (for a robot's computer) has none of
//! these flags, and its runs are watched by nothing of Rerun.

use std::path::Path;

use navtwin::base::error::Result;
use navtwin::run::observe::RunObserver;

/// Where a run's Rerun recording goes.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ViewerArgs {
    /// Save a Rerun recording of the run to this .rrd file.
    #[cfg(feature = "viewer")]
    #[arg(long)]
    pub rrd: Option<std::path::PathBuf>,
    /// Start a Rerun viewer (`rerun` on PATH) and stream the run to it.
    #[cfg(feature = "viewer")]
    #[arg(long)]
    pub spawn: bool,
    /// Stream the run to a running Rerun viewer (default address if no URL).
    #[cfg(feature = "viewer")]
    #[arg(long, num_args = 0..=1, default_missing_value = navtwin::edges::viewer::sink::DEFAULT_URL)]
    pub connect: Option<String>,
}

#[cfg(feature = "viewer")]
impl ViewerArgs {
    fn destinations(&self) -> navtwin::edges::viewer::Destinations {
        navtwin::edges::viewer::Destinations {
            rrd: self.rrd.clone(),
            spawn: self.spawn,
            connect: self.connect.clone(),
        }
    }

    /// Fails before a run when a destination cannot work (no folder for
    /// the `.rrd`, no `rerun` to spawn, no viewer listening).
    pub fn check(&self) -> Result<()> {
        self.destinations().check()
    }

    /// Whether any recording was asked for.
    pub fn any(&self) -> bool {
        self.destinations().any()
    }

    /// The `.rrd` file, if one was asked for.
    pub fn rrd(&self) -> Option<&Path> {
        self.rrd.as_deref()
    }

    /// Runs `body` with the Rerun recorder among its observers when a
    /// recording was asked for; the `.rrd` appears only if it succeeds.
    pub fn watch<T>(
        &self,
        name: &str,
        body: impl FnOnce(&mut [&mut dyn RunObserver]) -> Result<T>,
    ) -> Result<T> {
        if self.any() {
            navtwin::edges::viewer::with_recorder(name, &self.destinations(), |r| body(&mut [r]))
        } else {
            body(&mut [])
        }
    }

    /// What the recording holds, read back with Rerun's decoder.
    pub fn describe(&self) -> Result<Option<String>> {
        let Some(path) = self.rrd() else {
            return Ok(None);
        };
        let found = navtwin::edges::viewer::contents::read(path)?;
        Ok(Some(format!(
            "  recording {}: {} entities, {} rows on sim_time",
            path.display(),
            found.rows.len() + found.statics.len(),
            found.rows.values().sum::<usize>()
        )))
    }
}

#[cfg(not(feature = "viewer"))]
impl ViewerArgs {
    /// Nothing to check: this build has no viewer.
    pub fn check(&self) -> Result<()> {
        Ok(())
    }

    /// No recording: this build has no viewer.
    pub fn any(&self) -> bool {
        false
    }

    /// No `.rrd`: this build has no viewer.
    pub fn rrd(&self) -> Option<&Path> {
        None
    }

    /// Runs `body` watched by nothing of Rerun.
    pub fn watch<T>(
        &self,
        _name: &str,
        body: impl FnOnce(&mut [&mut dyn RunObserver]) -> Result<T>,
    ) -> Result<T> {
        body(&mut [])
    }

    /// Nothing recorded.
    pub fn describe(&self) -> Result<Option<String>> {
        Ok(None)
    }
}
