//! When the node publishes and how it keeps to the wall clock: the output times the rate
//! parameters give, and the sleep (or the lag) after each step.

use std::time::{Duration, Instant};

/// When to publish, and how to pace: what the rate parameters say now.
pub(super) struct Rates {
    pub(super) publish_every: f64,
    pub(super) next_pub: u64,
    pub(super) skin_every: f64,
    pub(super) next_skin: u64,
    pub(super) realtime_factor: f64,
    /// Wall clock and sim time the pacing counts from.
    pub(super) pace_from: (Instant, f64),
    /// Steps that ended more than one step behind the wall clock (real-time pacing only), and
    /// the most behind, s.
    pub(super) late: u64,
    pub(super) worst_lag: f64,
}

impl Rates {
    pub(super) fn new(publish_hz: f64, skin_hz: f64, realtime_factor: f64, t0: Instant) -> Rates {
        Rates {
            publish_every: 1.0 / publish_hz,
            next_pub: 0,
            skin_every: 1.0 / skin_hz,
            next_skin: 0,
            realtime_factor,
            pace_from: (t0, 0.0),
            late: 0,
            worst_lag: 0.0,
        }
    }

    /// The next publish time, s.
    pub(super) fn t_pub(&self) -> f64 {
        self.next_pub as f64 * self.publish_every
    }

    pub(super) fn t_skin(&self) -> f64 {
        self.next_skin as f64 * self.skin_every
    }

    /// After a step that reached sim time `t` with steps of `dt`: sleep until the wall clock
    /// catches up (real-time factor 0: as fast as possible), or count the lag.
    pub(super) fn pace(&mut self, t: f64, dt: f64) {
        if self.realtime_factor <= 0.0 {
            return;
        }
        let (wall0, sim0) = self.pace_from;
        let due = wall0 + Duration::from_secs_f64((t - sim0) / self.realtime_factor);
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        } else {
            let lag = (now - due).as_secs_f64();
            self.worst_lag = self.worst_lag.max(lag);
            if lag > dt / self.realtime_factor {
                self.late += 1;
            }
        }
    }
}
