//! SIGINT and SIGTERM as a flag that long commands poll: a served run, a
//! headless run or a sweep notices it between steps, closes what it wrote
//! and exits with the shell's code for the signal (130 or 143).

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::base::error::{Error, Result};
use crate::base::signal::Signal;

static RAISED: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// Starts catching SIGINT and SIGTERM (once per process; later calls do
/// nothing). Until then, they end the process at once as usual.
pub fn install() -> Result<()> {
    if RAISED.get().is_some() {
        return Ok(());
    }
    let flag = Arc::new(AtomicUsize::new(0));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_usize(signal, Arc::clone(&flag), signal as usize)
            .map_err(|e| Error::Request(format!("cannot catch signal {signal}: {e}")))?;
    }
    let _ = RAISED.set(flag);
    Ok(())
}

/// The signal received since [`install`], if any.
pub fn requested() -> Option<Signal> {
    let raised = RAISED.get()?.load(Ordering::Relaxed);
    match raised as i32 {
        0 => None,
        signal_hook::consts::SIGTERM => Some(Signal::Terminate),
        _ => Some(Signal::Interrupt),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_are_the_shells() {
        assert_eq!(Signal::Interrupt.exit_code(), 130);
        assert_eq!(Signal::Terminate.exit_code(), 143);
    }

    #[test]
    fn a_raised_sigterm_is_seen_as_terminate() {
        install().unwrap();
        assert_eq!(requested(), None);
        signal_hook::low_level::raise(signal_hook::consts::SIGTERM).unwrap();
        assert_eq!(requested(), Some(Signal::Terminate));
        RAISED.get().unwrap().store(0, Ordering::Relaxed);
    }
}
