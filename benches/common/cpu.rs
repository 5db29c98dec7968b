//! CPU clocks for the timed benchmarks: this thread's, or the process's.

/// CPU seconds of `clock` so far.
fn seconds(clock: libc::clockid_t) -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes the timespec it is given and nothing else.
    unsafe { libc::clock_gettime(clock, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// This thread's CPU seconds so far.
pub fn thread() -> f64 {
    seconds(libc::CLOCK_THREAD_CPUTIME_ID)
}

/// This process's CPU seconds so far.
pub fn process() -> f64 {
    seconds(libc::CLOCK_PROCESS_CPUTIME_ID)
}
