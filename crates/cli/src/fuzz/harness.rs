//! The runner of the generated-input tests, the CLI's and the core's (tests/it/fuzz):
//! proptest with the case count and seed of the test command (or of `scripts/fuzz.sh`), a
//! watchdog that turns a hung case into a failure naming it, and a count of the cases run.
//!
//! - **Cases.** `PROPTEST_CASES` when set (scripts/fuzz.sh sets it per test), otherwise the
//!   test's own count (a few thousand: what the test command runs).
//! - **Seed.** `PROPTEST_RNG_SEED` when set, otherwise [`SEED`]: the test command runs the
//!   same cases every time, and a failure is reproduced by its seed and count.
//! - **Hangs.** Every case is registered with a watchdog thread; a case still running after
//!   [`HANG`] (every case takes well under a second) makes it print the case and abort the
//!   test binary, so that a hang is a failure naming its input, not a test that never ends.
//!   proptest's own `timeout` runs every case in a child process, far too slow for 10⁶ cases.
//! - No regression files: a failure's minimal case is printed, and a bug it finds gets a
//!   test of its own.

use std::collections::BTreeMap;
use std::fmt::Debug;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use proptest::strategy::Strategy;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};

/// The seed of the test command's runs.
pub(crate) const SEED: u64 = 30;

/// A case running longer than this has hung (no case of these tests needs a second).
pub(crate) const HANG: Duration = Duration::from_secs(60);

/// The cases running now, by runner: when each started and what it is.
fn running() -> &'static Mutex<BTreeMap<u64, (Instant, String)>> {
    static RUNNING: OnceLock<Mutex<BTreeMap<u64, (Instant, String)>>> = OnceLock::new();
    RUNNING.get_or_init(|| {
        std::thread::spawn(|| {
            loop {
                std::thread::sleep(Duration::from_millis(500));
                let cases = running().lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                if let Some((_, (t, case))) = cases.iter().find(|(_, (t, _))| t.elapsed() > HANG) {
                    eprintln!("a generated case has run for {:.0?} (a hang): {case}", t.elapsed());
                    std::process::abort();
                }
            }
        });
        Mutex::new(BTreeMap::new())
    })
}

/// Run `test` on `cases` values of `strategy` (`PROPTEST_CASES` overrides the count); a
/// failure panics with proptest's minimal failing case. Prints `NAME: N cases passed`.
pub(crate) fn check<S>(name: &str, cases: u32, strategy: S, test: impl Fn(S::Value) -> Result<(), TestCaseError>)
where
    S: Strategy,
    S::Value: Debug,
{
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let defaults = Config::default();
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(cases);
    let seed = match defaults.rng_seed {
        RngSeed::Fixed(s) => s,
        RngSeed::Random => SEED,
    };
    let config = Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        max_shrink_iters: 4096,
        max_shrink_time: 60_000,
        ..defaults
    };
    let slot = NEXT.fetch_add(1, Ordering::Relaxed);
    let ran = AtomicU64::new(0);
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |value| {
        running().lock().unwrap().insert(slot, (Instant::now(), format!("{name}: {value:?}")));
        ran.fetch_add(1, Ordering::Relaxed);
        let r = test(value);
        running().lock().unwrap().remove(&slot);
        r
    });
    running().lock().unwrap_or_else(std::sync::PoisonError::into_inner).remove(&slot);
    if let Err(e) = result {
        panic!("{name} (seed {seed}, {cases} cases): {e}");
    }
    eprintln!("{name}: {} cases passed (seed {seed})", ran.load(Ordering::Relaxed));
}

/// `Err` unless `cond`, with `msg`.
macro_rules! ensure {
    ($cond:expr, $($msg:tt)+) => {{
        let holds: bool = $cond;
        if !holds {
            return Err(proptest::test_runner::TestCaseError::fail(format!($($msg)+)));
        }
    }};
}
pub(crate) use ensure;
