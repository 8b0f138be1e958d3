//! Reconnection backoff: exponential from a short first delay, capped, with jitter, and reset only by a
//! connection that got as far as an agreed handshake (a robot that refuses this station's certificate
//! lets the QUIC handshake finish first, so resetting on that would retry ten times a second). Pure: the
//! jitter comes from a small generator seeded by the caller, so it is tested without waiting.

use std::time::Duration;

/// Exponential backoff state.
#[derive(Debug, Clone)]
pub struct Backoff {
    initial: Duration,
    maximum: Duration,
    next: Duration,
    random: u64,
}

impl Default for Backoff {
    fn default() -> Self {
        Backoff::new(Duration::from_millis(100), Duration::from_secs(5))
    }
}

impl Backoff {
    /// Start at `initial`, doubling up to `maximum`.
    pub fn new(initial: Duration, maximum: Duration) -> Self {
        Backoff {
            initial,
            maximum,
            next: initial,
            random: 0x9E37_79B9_7F4A_7C15,
        }
    }

    /// The same backoff with its jitter seeded by `seed` (stations started together then spread out).
    pub fn seeded(mut self, seed: u64) -> Self {
        self.random = seed | 1;
        self
    }

    /// The delay before the next attempt: between half and all of the current step, which doubles for
    /// the attempt after, up to the maximum.
    pub fn next_delay(&mut self) -> Duration {
        let step = self.next;
        self.next = (self.next * 2).min(self.maximum);
        // xorshift64: plenty for spreading retries, and reproducible.
        self.random ^= self.random << 13;
        self.random ^= self.random >> 7;
        self.random ^= self.random << 17;
        let fraction = (self.random >> 11) as f64 / (1u64 << 53) as f64;
        step.mul_f64(0.5 + 0.5 * fraction)
    }

    /// Retry only at the slowest pace from now on (the failure needs a person, for example pairing).
    pub fn slowest(&mut self) {
        self.next = self.maximum;
    }

    /// A connection succeeded: start from the first delay again.
    pub fn reset(&mut self) {
        self.next = self.initial;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_double_up_to_the_cap_with_jitter_and_reset() {
        let mut backoff = Backoff::default().seeded(7);
        let steps = [100, 200, 400, 800, 1600, 3200, 5000, 5000];
        for step in steps {
            let delay = backoff.next_delay().as_millis();
            assert!(
                delay >= step / 2 && delay <= step,
                "delay {delay} ms outside half to all of {step} ms"
            );
        }
        backoff.reset();
        assert!(backoff.next_delay() <= Duration::from_millis(100));
        backoff.slowest();
        assert!(backoff.next_delay() >= Duration::from_millis(2500));
    }

    #[test]
    fn two_seeds_spread_out() {
        let mut first = Backoff::default().seeded(1);
        let mut second = Backoff::default().seeded(2);
        let differ = (0..5).any(|_| first.next_delay() != second.next_delay());
        assert!(
            differ,
            "jitter that does not differ between stations does not spread them"
        );
    }
}
