//! The virtual entity a person looks at: a run logged to Rerun, saved as an
//! `.rrd`, streamed to a viewer we spawn or to one already running.
//!
//! Everything is on the `sim_time` timeline, in the `map` frame (x right,
//! y up as in REP-103: the map-frame roots carry a flip for the 2D view),
//! under the paths in [`entities`]. Nothing here runs unless a destination
//! is asked for ([`sink::Destinations::any`]).

pub mod blueprint; // the layout a recording opens with
pub mod contents; // a recording read back: rows per entity
pub mod entities; // the entity paths
pub mod geometry; // footprints, scan endpoints, ellipses, colour scale
pub mod layers; // the static world, grid and field layers
pub mod recorder; // the run observer that logs
pub mod rerun_error; // Rerun's errors as ours
pub mod sink; // .rrd file, spawned viewer, running viewer

use crate::base::error::Result;
use crate::run::observe::RunObserver;

pub use recorder::RerunRecorder;
pub use sink::Destinations;

/// Opens a recording for the scenario called `name`, lets `run` drive it
/// with the Rerun recorder as one of its observers, and closes it: the
/// `.rrd` appears only if the run succeeds.
pub fn with_recorder<T>(
    name: &str,
    destinations: &Destinations,
    run: impl FnOnce(&mut dyn RunObserver) -> Result<T>,
) -> Result<T> {
    let stream = destinations.open(name)?;
    let mut recorder = RerunRecorder::new(stream);
    let outcome = run(&mut recorder);
    let stream = recorder.into_stream();
    match outcome {
        Ok(value) => {
            destinations.finish(stream)?;
            Ok(value)
        }
        Err(e) => {
            destinations.abandon(stream);
            Err(e)
        }
    }
}
