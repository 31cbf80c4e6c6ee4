//! Interruptions. SIGINT (Ctrl-C), SIGTERM (`scancel` and Slurm's time limit, `timeout`,
//! systemd, container runtimes) and SIGHUP (a closed terminal) stop a sweep the same way:
//! the first asks it to stop between windows (it then discards its output and exits with
//! 128 + the signal's number, one line on stderr); a second one exits at once.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// The first interrupting signal received (0: none).
static RECEIVED: AtomicI32 = AtomicI32::new(0);

/// The first interrupting signal received: its number and name.
pub(crate) fn received() -> Option<(i32, &'static str)> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        s => Some((s, name(s))),
    }
}

fn name(signal: i32) -> &'static str {
    match signal {
        1 => "SIGHUP",
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}

/// Handle SIGINT, SIGTERM and SIGHUP from now on; the flag returned is set by the first.
/// Call it only where that flag is watched (the sweep): a handled signal no longer stops
/// the process by itself.
#[cfg(unix)]
pub(crate) fn install() -> Arc<AtomicBool> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
        std::thread::spawn(move || {
            for s in signals.forever() {
                if RECEIVED.compare_exchange(0, s, Ordering::SeqCst, Ordering::SeqCst).is_ok() {
                    flag.store(true, Ordering::SeqCst);
                } else {
                    crate::output::remove_named_temp();
                    eprintln!("Error: interrupted by {} again; stopped at once, no output was written", name(s));
                    std::process::exit(128 + s);
                }
            }
        });
    }
    stop
}

/// Ctrl-C where there are no Unix signals.
#[cfg(not(unix))]
pub(crate) fn install() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if RECEIVED.swap(2, Ordering::SeqCst) == 0 {
            flag.store(true, Ordering::SeqCst);
        } else {
            crate::output::remove_named_temp();
            eprintln!("Error: interrupted again; stopped at once, no output was written");
            std::process::exit(130);
        }
    });
    stop
}
