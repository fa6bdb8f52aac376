//! SIGTERM as a request to stop: what Slurm sends before a time limit, on preemption and on
//! `scancel`, some seconds before SIGKILL (its `KillWait`). A training stage then saves its
//! in-stage state at its next logging window and the process exits with an error naming it;
//! the rerun (a requeued task, or any later `eda run`) continues from that state.
//!
//! The flag is process-wide because a signal is: the handler only stores to an atomic, which is
//! all a signal handler may do, and the training loops read it through
//! [`eda_models::StopRequest`].

use std::sync::atomic::{AtomicBool, Ordering};

use eda_models::StopRequest;

static TERMINATE: AtomicBool = AtomicBool::new(false);

extern "C" fn on_terminate(_: libc::c_int) {
    TERMINATE.store(true, Ordering::SeqCst);
}

/// Makes SIGTERM a stop request (the `eda` binary calls this first).
pub fn install() {
    let handler: extern "C" fn(libc::c_int) = on_terminate;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGTERM, handler as libc::sighandler_t);
    }
}

/// The stop request training loops honour, at multiples of `granularity` steps (never set
/// unless [`install`] was called: a library user keeps SIGTERM's default).
pub fn stop_request(granularity: usize) -> StopRequest {
    StopRequest { flag: &TERMINATE, granularity }
}
