//! Per-run times from criterion's `iter_custom`, for benches whose runs report their own
//! elapsed time (an upload times itself from MISSION_COUNT to the ACK), and their median.
//!
//! Criterion calls the routine during warm-up with 1, 2, 4, … iterations until the warm-up time
//! has passed; a group that sets `warm_up_time` to a millisecond makes that exactly one call,
//! the one [`Samples`] leaves out.

use std::cell::RefCell;
use std::time::Duration;

/// The warm-up to give a group timed through [`Samples`]: one call of the routine.
pub const ONE_WARM_UP_CALL: Duration = Duration::from_millis(1);

/// The median of `v` (not empty).
pub fn median(v: &[Duration]) -> Duration {
    assert!(!v.is_empty());
    let mut v = v.to_vec();
    v.sort();
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2
    }
}

/// Times of every sample of `iter_custom` after criterion's warm-up call.
#[derive(Debug, Default)]
pub struct Samples(RefCell<(bool, Vec<Duration>)>);

impl Samples {
    /// No samples yet; the next call is criterion's warm-up.
    pub fn new() -> Samples {
        Samples::default()
    }
    /// Record one call of `iter_custom` (`iters` runs, each timed by `run`); the first call is
    /// criterion's warm-up and is not kept.
    pub fn record(&self, iters: u64, mut run: impl FnMut() -> Duration) -> Duration {
        let mut total = Duration::ZERO;
        let mut each = Vec::new();
        for _ in 0..iters {
            let d = run();
            each.push(d);
            total += d;
        }
        let mut s = self.0.borrow_mut();
        if s.0 {
            s.1.extend(each);
        }
        s.0 = true;
        total
    }
    /// How many runs were kept.
    pub fn kept(&self) -> usize {
        self.0.borrow().1.len()
    }
    /// The median sample; `None` when criterion skipped the case (a filter on the command line).
    pub fn median(&self) -> Option<Duration> {
        let s = self.0.borrow();
        (!s.1.is_empty()).then(|| median(&s.1))
    }
}
