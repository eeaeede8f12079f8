//! The retransmission timeout, from measured round trips: Jacobson and Karels' estimator as
//! RFC 6298 states it (section numbers below are the RFC's).
//!
//! A mission transfer is a chain of request → answer exchanges, so each answer to a message
//! sent once is a round-trip sample (Karn's rule: an answer to a message sent twice could
//! answer either copy, so it is no sample; the machines only report clean ones). The timeout
//! is `SRTT + max(G, 4·RTTVAR)` (2.3), doubled on each timeout (5.5) and clamped between a
//! floor and a ceiling (`--timeout-ms`). Before the first sample it is [`INITIAL`] (2.1 says
//! 1 s), backed off the same way.
//!
//! The initial timeout is half a second, below ArduPilot's 1 s re-request timer, for a reason
//! of the upload: there the vehicle re-asks on its own timer, and a re-asked request looks
//! like a late answer to the item sent once. An estimator that waited longer than the
//! vehicle's timer would take its re-asks for round trips of a second; one that probes first
//! sees them only as answers to a probe, which are no samples.
//!
//! Two choices differ from TCP, because a MAVLink radio is not the Internet: loss on a radio is
//! noise, not congestion, and some vehicles abandon a transfer after a few seconds without a
//! request (docs/mavlink.md), so the back-off stops at [`MAX_BACKOFF`] doublings of the
//! estimate; and the floor is tens of milliseconds, not RFC's 1 s (2.4), so that a loopback
//! SITL's lost packet costs milliseconds, not a second.

use std::time::Duration;

/// The clock granularity G of RFC 6298 (2.3): the least variance term.
const GRANULARITY: Duration = Duration::from_millis(1);

/// At most this many doublings of the estimate on repeated timeouts (×8).
pub const MAX_BACKOFF: u32 = 3;

/// The timeout before the first sample (clamped like the others).
pub const INITIAL: Duration = Duration::from_millis(500);

/// The default floor of the timeout: well above a loopback SITL's round trip (a few
/// milliseconds), far below a radio's (~100 ms).
pub const DEFAULT_FLOOR: Duration = Duration::from_millis(20);

/// A link's round-trip estimate and the retransmission timeout it gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RttEstimator {
    floor: Duration,
    ceiling: Duration,
    /// (SRTT, RTTVAR) once a sample was taken.
    estimate: Option<(Duration, Duration)>,
    backoff: u32,
}

impl RttEstimator {
    /// No samples yet; timeouts clamped to `floor..=ceiling` (a floor above the ceiling is
    /// lowered to it, so `floor == ceiling` is a fixed timer).
    pub fn new(floor: Duration, ceiling: Duration) -> Self {
        RttEstimator {
            floor: floor.min(ceiling),
            ceiling,
            estimate: None,
            backoff: 0,
        }
    }

    /// A round trip of `rtt` was measured on a message sent once (2.2, 2.3); it ends any
    /// back-off (5.7's new RTO comes from the sample).
    pub fn sample(&mut self, rtt: Duration) {
        self.estimate = Some(match self.estimate {
            None => (rtt, rtt / 2),
            Some((srtt, rttvar)) => {
                // RTTVAR ← ¾ RTTVAR + ¼ |SRTT − R'|, then SRTT ← ⅞ SRTT + ⅛ R' (2.3).
                let deviation = srtt.abs_diff(rtt);
                (srtt * 7 / 8 + rtt / 8, rttvar * 3 / 4 + deviation / 4)
            }
        });
        self.backoff = 0;
    }

    /// A wait ran out: the next timeout is twice as long, up to [`MAX_BACKOFF`] doublings (5.5).
    pub fn back_off(&mut self) {
        self.backoff = (self.backoff + 1).min(MAX_BACKOFF);
    }

    /// The retransmission timeout now.
    pub fn rto(&self) -> Duration {
        let base = match self.estimate {
            None => INITIAL,
            Some((srtt, rttvar)) => srtt + GRANULARITY.max(rttvar * 4),
        };
        (base * (1 << self.backoff)).clamp(self.floor, self.ceiling)
    }

    /// The smoothed round trip, once measured.
    pub fn srtt(&self) -> Option<Duration> {
        self.estimate.map(|(srtt, _)| srtt)
    }

    /// The same estimate under other clamps (a new transfer with other options on the same
    /// link keeps what was measured).
    pub fn clamped(self, floor: Duration, ceiling: Duration) -> Self {
        RttEstimator {
            estimate: self.estimate,
            ..RttEstimator::new(floor, ceiling)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: fn(u64) -> Duration = Duration::from_millis;

    #[test]
    fn before_any_sample_the_timeout_is_half_a_second_backed_off_to_the_ceiling() {
        let mut r = RttEstimator::new(MS(20), MS(1500));
        assert_eq!(r.rto(), MS(500));
        r.back_off();
        assert_eq!(r.rto(), MS(1000));
        r.back_off();
        assert_eq!(r.rto(), MS(1500), "no back-off beyond the ceiling");
        assert_eq!(r.srtt(), None);
        // A fixed timer is fixed before the first sample too.
        assert_eq!(RttEstimator::new(MS(100), MS(100)).rto(), MS(100));
    }

    #[test]
    fn the_first_sample_sets_srtt_and_half_of_it_as_variance() {
        let mut r = RttEstimator::new(MS(20), MS(1500));
        r.sample(MS(100));
        // SRTT 100, RTTVAR 50: RTO = 100 + 4·50 = 300 (RFC 6298 2.2).
        assert_eq!(r.srtt(), Some(MS(100)));
        assert_eq!(r.rto(), MS(300));
    }

    #[test]
    fn a_steady_round_trip_converges_to_it() {
        let mut r = RttEstimator::new(MS(20), MS(1500));
        r.sample(MS(400));
        for _ in 0..60 {
            r.sample(MS(100));
        }
        let srtt = r.srtt().unwrap();
        assert!(srtt.abs_diff(MS(100)) < MS(1), "{srtt:?}");
        // The variance decays by ¾ per sample: RTO comes down to SRTT + G.
        assert!(r.rto().abs_diff(MS(101)) < MS(2), "{:?}", r.rto());
    }

    #[test]
    fn jitter_keeps_the_timeout_above_the_slowest_round_trips() {
        let mut r = RttEstimator::new(MS(20), MS(1500));
        // 100 ms ± 40 ms, alternating: the variance term covers the spread.
        for k in 0..200 {
            r.sample(if k % 2 == 0 { MS(60) } else { MS(140) });
        }
        let rto = r.rto();
        assert!(rto > MS(140) && rto < MS(400), "{rto:?}");
    }

    #[test]
    fn timeouts_double_up_to_three_times_and_a_sample_ends_the_back_off() {
        let mut r = RttEstimator::new(MS(1), MS(10_000));
        r.sample(MS(100)); // RTO 300
        let mut seen = vec![r.rto()];
        for _ in 0..5 {
            r.back_off();
            seen.push(r.rto());
        }
        assert_eq!(
            seen,
            [MS(300), MS(600), MS(1200), MS(2400), MS(2400), MS(2400)]
        );
        r.sample(MS(100));
        assert!(r.rto() < MS(300));
    }

    #[test]
    fn the_clamps_hold_both_ways() {
        let mut r = RttEstimator::new(MS(20), MS(500));
        r.sample(Duration::from_micros(300)); // loopback: 0.3 ms
        assert_eq!(r.rto(), MS(20), "the floor");
        let mut r = RttEstimator::new(MS(20), MS(500));
        r.sample(MS(700)); // longer than the ceiling
        assert_eq!(r.rto(), MS(500), "the ceiling");
        // A floor above the ceiling is a fixed timer at the ceiling.
        let mut r = RttEstimator::new(MS(900), MS(100));
        r.sample(MS(1));
        assert_eq!(r.rto(), MS(100));
        // Re-clamping keeps the estimate.
        let mut r = RttEstimator::new(MS(20), MS(1500));
        r.sample(MS(100));
        assert_eq!(r.clamped(MS(20), MS(200)).rto(), MS(200));
        assert_eq!(r.clamped(MS(20), MS(200)).srtt(), Some(MS(100)));
    }
}
