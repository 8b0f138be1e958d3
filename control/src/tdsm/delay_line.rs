//! The time-delay taps: turns the 83 Hz sensor-frame stream into one feature vector per walk phase.
//!
//! Frames are sampled every `sample_period` of robot time; the last N samples of the K signals form the
//! window handed to the network when the walk phase changes (the paper classifies at the end of every
//! 0.4 s phase with the samples at t−2, t−1 and t). A sample is either the frame at the sample instant or,
//! with [`Sampling::BinMean`], the mean of the frames since the previous sample. Every buffer is allocated
//! when the line is built, so pushing frames allocates nothing.

use protocol::{GaitTag, SensorFrame};

use super::features::{FeatureSpec, FeatureSpecError, Sampling, Signal};

/// Why a phase produced no feature vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// A sample in the window holds NaN or infinity.
    NotFinite,
    /// Fewer than N samples since walking started, or the phase began before the first frame seen.
    Incomplete,
    /// The stream divides the period into another number of phases than the model.
    PhaseCountMismatch {
        /// Phases per period in the sensor frames.
        stream: u16,
        /// Phases per period the model was trained with.
        model: u16,
    },
    /// The phase was shorter than the window (N samples span (N − 1) sample periods), so the window
    /// would mix earlier phases into this phase's network: the gait's timing is not the model's (the
    /// 0.8 s walk against a model trained at the paper's 12.8 s period, for example).
    PhaseTooShort {
        /// How long the phase lasted, from its first frame to its last, ns.
        phase_ns: u64,
        /// The span the window needs, ns.
        window_ns: u64,
    },
}

/// What a finished phase yielded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindowContent<'a> {
    /// K·N raw (unnormalised) values, oldest sample first, signals in spec order within a sample.
    Features(&'a [f64]),
    /// No usable window.
    Skipped(SkipReason),
}

/// A walk phase that just ended, and its window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseWindow<'a> {
    /// Walk period the phase belongs to.
    pub cycle: u64,
    /// Phase index within the period.
    pub phase: u16,
    /// Gait the agent ran during the phase's last frame.
    pub gait: GaitTag,
    /// Robot time of the last frame of the phase, ns.
    pub end_time_ns: u64,
    /// The largest angular rate about the horizontal axes seen in any frame of the phase, √(GyrX² +
    /// GyrY²) in rad/s: a push or a stumble shows up here, whatever the feature spec reads.
    pub peak_angular_rate: f64,
    /// The features, or why there are none.
    pub content: WindowContent<'a>,
}

/// Phase-boundary bookkeeping for the phase in progress.
#[derive(Debug, Clone, Copy)]
struct PhaseInProgress {
    cycle: u64,
    index: u16,
    phase_count: u16,
    seen_from_start: bool,
    first_time_ns: u64,
    last_time_ns: u64,
    gait: GaitTag,
    peak_angular_rate: f64,
}

/// Samples a frame stream and emits one [`PhaseWindow`] per finished phase.
#[derive(Debug, Clone)]
pub struct DelayLine {
    signals: Vec<Signal>,
    delays: usize,
    sample_period_ns: u64,
    sampling: Sampling,
    /// Per signal, the sum of the frames since the last sample ([`Sampling::BinMean`]).
    bin_sum: Vec<f64>,
    bin_frames: u32,
    phase_count: u16,
    /// Ring of the last `delays` samples, each `signals.len()` wide.
    ring: Vec<f64>,
    ring_head: usize,
    ring_filled: usize,
    window: Vec<f64>,
    next_sample_ns: Option<u64>,
    phase: Option<PhaseInProgress>,
    skipped_not_finite: u64,
}

/// A phase that starts later than this fraction into it when first seen was not observed from its start.
const LATE_START_FRACTION: f32 = 0.1;

impl DelayLine {
    /// A delay line for `spec`; fails if the spec is invalid.
    pub fn new(spec: &FeatureSpec) -> Result<DelayLine, FeatureSpecError> {
        spec.validate()?;
        let inputs = spec.input_count();
        let sample_period_ns = u64::try_from(spec.sample_period.as_nanos()).unwrap_or(u64::MAX);
        Ok(DelayLine {
            signals: spec.signals.clone(),
            delays: spec.delays,
            sample_period_ns,
            sampling: spec.sampling,
            bin_sum: vec![0.0; spec.signals.len()],
            bin_frames: 0,
            phase_count: spec.phase_count,
            ring: vec![0.0; inputs],
            ring_head: 0,
            ring_filled: 0,
            window: vec![0.0; inputs],
            next_sample_ns: None,
            phase: None,
            skipped_not_finite: 0,
        })
    }

    /// Phases skipped so far because a sample was NaN or infinite.
    pub fn skipped_not_finite(&self) -> u64 {
        self.skipped_not_finite
    }

    /// Forget everything: the next phase starts a new window.
    pub fn reset(&mut self) {
        self.ring_head = 0;
        self.ring_filled = 0;
        self.next_sample_ns = None;
        self.phase = None;
        self.bin_sum.iter_mut().for_each(|sum| *sum = 0.0);
        self.bin_frames = 0;
    }

    /// Feed one frame. Returns the window of the phase that ended just before this frame, if one did.
    pub fn push(&mut self, frame: &SensorFrame) -> Option<PhaseWindow<'_>> {
        let Some(walk) = frame.phase else {
            // Not walking: windows must not straddle a stop.
            self.reset();
            return None;
        };
        if self
            .phase
            .is_some_and(|phase| frame.robot_time_ns < phase.last_time_ns)
        {
            // The robot clock went backwards: a restarted agent.
            self.reset();
        }
        let finished = match self.phase {
            Some(phase) if (phase.cycle, phase.index) != (walk.cycle, walk.index) => Some(phase),
            _ => None,
        };
        let content = finished.map(|phase| self.close_window(&phase));
        let first_time_ns = match (self.phase, finished) {
            (Some(phase), None) => phase.first_time_ns,
            _ => frame.robot_time_ns,
        };
        let seen_from_start = match (self.phase, finished) {
            (None, _) => walk.fraction <= LATE_START_FRACTION,
            (Some(_), Some(_)) => true,
            (Some(phase), None) => phase.seen_from_start,
        };
        let gyroscope = &frame.imu.gyroscope;
        let angular_rate = f64::from(gyroscope.x).hypot(f64::from(gyroscope.y));
        // f64::max ignores a NaN reading: the phase's features decide whether a NaN skips it.
        let peak_angular_rate = match (self.phase, finished) {
            (Some(phase), None) => phase.peak_angular_rate.max(angular_rate),
            _ => 0.0_f64.max(angular_rate),
        };
        self.phase = Some(PhaseInProgress {
            cycle: walk.cycle,
            index: walk.index,
            phase_count: walk.phase_count,
            seen_from_start,
            first_time_ns,
            last_time_ns: frame.robot_time_ns,
            gait: frame.agent.gait,
            peak_angular_rate,
        });
        self.sample(frame);
        let (phase, content) = (finished?, content?);
        let content = match content {
            Ok(()) => WindowContent::Features(&self.window),
            Err(reason) => WindowContent::Skipped(reason),
        };
        Some(PhaseWindow {
            cycle: phase.cycle,
            phase: phase.index,
            gait: phase.gait,
            end_time_ns: phase.last_time_ns,
            peak_angular_rate: phase.peak_angular_rate,
            content,
        })
    }

    /// Copy the ring into the window buffer, oldest sample first, and check it.
    fn close_window(&mut self, phase: &PhaseInProgress) -> Result<(), SkipReason> {
        if phase.phase_count != self.phase_count {
            return Err(SkipReason::PhaseCountMismatch {
                stream: phase.phase_count,
                model: self.phase_count,
            });
        }
        if !phase.seen_from_start || self.ring_filled < self.delays {
            return Err(SkipReason::Incomplete);
        }
        let window_ns = self
            .sample_period_ns
            .saturating_mul(u64::try_from(self.delays.saturating_sub(1)).unwrap_or(u64::MAX));
        let phase_ns = phase.last_time_ns.saturating_sub(phase.first_time_ns);
        if phase_ns < window_ns {
            return Err(SkipReason::PhaseTooShort { phase_ns, window_ns });
        }
        let width = self.signals.len();
        for delay in 0..self.delays {
            // ring_head is the slot the next sample goes to, which is the oldest one once the ring is full.
            let slot = (self.ring_head + delay) % self.delays;
            self.window[delay * width..(delay + 1) * width]
                .copy_from_slice(&self.ring[slot * width..(slot + 1) * width]);
        }
        if self.window.iter().all(|value| value.is_finite()) {
            Ok(())
        } else {
            self.skipped_not_finite += 1;
            Err(SkipReason::NotFinite)
        }
    }

    /// Take a sample if the sample clock says so.
    fn sample(&mut self, frame: &SensorFrame) {
        let now = frame.robot_time_ns;
        if self.sampling == Sampling::BinMean {
            // Every frame counts towards the next sample; a NaN makes that sample NaN, so its phase skips.
            for (sum, signal) in self.bin_sum.iter_mut().zip(&self.signals) {
                *sum += signal.read(frame);
            }
            self.bin_frames = self.bin_frames.saturating_add(1);
        }
        let due = self.next_sample_ns.is_none_or(|next| now >= next);
        if !due {
            return;
        }
        let width = self.signals.len();
        let slot = self.ring_head;
        let target = &mut self.ring[slot * width..(slot + 1) * width];
        match self.sampling {
            Sampling::Instant => {
                for (value, signal) in target.iter_mut().zip(&self.signals) {
                    *value = signal.read(frame);
                }
            }
            Sampling::BinMean => {
                let frames = f64::from(self.bin_frames.max(1));
                for (value, sum) in target.iter_mut().zip(self.bin_sum.iter_mut()) {
                    *value = *sum / frames;
                    *sum = 0.0;
                }
                self.bin_frames = 0;
            }
        }
        self.ring_head = (self.ring_head + 1) % self.delays;
        self.ring_filled = (self.ring_filled + 1).min(self.delays);
        let next = self
            .next_sample_ns
            .map_or(now, |next| next)
            .saturating_add(self.sample_period_ns);
        // After lost frames, restart the grid at this frame rather than taking a burst of catch-up samples.
        self.next_sample_ns = Some(if next <= now {
            now.saturating_add(self.sample_period_ns)
        } else {
            next
        });
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use protocol::WalkPhase;

    use super::*;

    fn spec() -> FeatureSpec {
        FeatureSpec {
            signals: vec![Signal::AngleY],
            delays: 3,
            sample_period: Duration::from_millis(100),
            phase_count: 4,
            sampling: Sampling::Instant,
        }
    }

    /// A frame every 12 ms whose pitch equals the time in seconds; phases last 0.4 s.
    fn frame(step: u64, phase_count: u16) -> SensorFrame {
        frame_with_phase_length(step, phase_count, 400_000_000)
    }

    fn frame_with_phase_length(step: u64, phase_count: u16, phase_length_ns: u64) -> SensorFrame {
        let time_ns = step * 12_000_000;
        let phase_number = time_ns / phase_length_ns;
        let mut frame = SensorFrame {
            sequence: step,
            robot_time_ns: time_ns,
            phase: Some(WalkPhase {
                cycle: phase_number / u64::from(phase_count),
                index: (phase_number % u64::from(phase_count)) as u16,
                phase_count,
                fraction: (time_ns % phase_length_ns) as f32 / phase_length_ns as f32,
            }),
            ..SensorFrame::default()
        };
        frame.imu.angles.pitch = time_ns as f32 * 1e-9;
        frame
    }

    #[test]
    fn emits_the_last_three_samples_of_each_phase_oldest_first() {
        let mut line = DelayLine::new(&spec()).unwrap();
        let mut windows = Vec::new();
        for step in 0..200 {
            if let Some(window) = line.push(&frame(step, 4))
                && let WindowContent::Features(values) = window.content
            {
                windows.push((window.cycle, window.phase, values.to_vec()));
            }
        }
        assert!(windows.len() >= 5, "{windows:?}");
        let (cycle, phase, values) = &windows[0];
        assert_eq!((*cycle, *phase), (0, 0));
        // Samples at 0.0, 0.108, 0.204, 0.300 s: the last three precede the 0.4 s boundary.
        assert_eq!(values.len(), 3);
        assert!(values[0] < values[1] && values[1] < values[2], "{values:?}");
        assert!((values[2] - 0.3).abs() < 0.013, "{values:?}");
        let (_, phase, _) = &windows[1];
        assert_eq!(*phase, 1);
    }

    #[test]
    fn a_nan_skips_that_phase_only_and_is_counted() {
        let mut line = DelayLine::new(&spec()).unwrap();
        let mut outcomes = Vec::new();
        for step in 0..140 {
            let mut frame = frame(step, 4);
            if (40..45).contains(&step) {
                frame.imu.angles.pitch = f32::NAN;
            }
            if let Some(window) = line.push(&frame) {
                outcomes.push(matches!(window.content, WindowContent::Features(_)));
            }
        }
        assert_eq!(line.skipped_not_finite(), 1, "{outcomes:?}");
        assert!(outcomes.iter().filter(|ok| **ok).count() >= 3, "{outcomes:?}");
    }

    #[test]
    fn a_phase_count_mismatch_is_reported_not_classified() {
        let mut line = DelayLine::new(&spec()).unwrap();
        let mut reasons = Vec::new();
        for step in 0..80 {
            if let Some(window) = line.push(&frame(step, 8)) {
                reasons.push(match window.content {
                    WindowContent::Skipped(reason) => Some(reason),
                    WindowContent::Features(_) => None,
                });
            }
        }
        assert!(!reasons.is_empty());
        let expected = Some(SkipReason::PhaseCountMismatch { stream: 8, model: 4 });
        assert!(reasons.iter().all(|reason| *reason == expected), "{reasons:?}");
    }

    #[test]
    fn joining_mid_phase_skips_the_partial_phase() {
        let mut line = DelayLine::new(&spec()).unwrap();
        let mut first = None;
        for step in 20..120 {
            if let Some(window) = line.push(&frame(step, 4)) {
                first.get_or_insert(window.content == WindowContent::Skipped(SkipReason::Incomplete));
            }
        }
        assert_eq!(first, Some(true));
    }

    #[test]
    fn phases_shorter_than_the_window_are_skipped() {
        // 50 ms phases (a 0.8 s walk in 16 phases) cannot hold three samples 0.1 s apart.
        let mut line = DelayLine::new(&spec()).unwrap();
        let mut reasons = Vec::new();
        for step in 0..200 {
            if let Some(window) = line.push(&frame_with_phase_length(step, 4, 50_000_000)) {
                reasons.push(match window.content {
                    WindowContent::Skipped(reason) => Some(reason),
                    WindowContent::Features(_) => None,
                });
            }
        }
        assert!(reasons.len() > 10, "{reasons:?}");
        assert!(reasons.iter().all(Option::is_some), "{reasons:?}");
        assert!(
            reasons.iter().any(|reason| matches!(
                reason,
                Some(SkipReason::PhaseTooShort {
                    window_ns: 200_000_000,
                    ..
                })
            )),
            "{reasons:?}"
        );
    }
    #[test]
    fn bin_mean_samples_average_the_frames_since_the_previous_sample() {
        let spec = FeatureSpec {
            sampling: Sampling::BinMean,
            ..spec()
        };
        let mut line = DelayLine::new(&spec).unwrap();
        let mut instant = DelayLine::new(&super::tests::spec()).unwrap();
        let mut windows = Vec::new();
        let mut instant_windows = Vec::new();
        for step in 0..120 {
            // The pitch ramps with time (as in `frame`) plus an alternating ±1 that the mean must cancel.
            let mut frame = frame(step, 4);
            let jitter = if step % 2 == 0 { 1.0 } else { -1.0 };
            frame.imu.angles.pitch += jitter;
            if let Some(window) = line.push(&frame)
                && let WindowContent::Features(values) = window.content
            {
                windows.push(values.to_vec());
            }
            if let Some(window) = instant.push(&frame)
                && let WindowContent::Features(values) = window.content
            {
                instant_windows.push(values.to_vec());
            }
        }
        // Phase 1 (0.4-0.8 s): samples at the frames of 0.504, 0.600 and 0.708 s (frames every 12 ms),
        // each the mean of the 8, 8 and 9 frames since the previous sample: the ramp's mean lags the
        // instant by half a bin, and the ±1 cancels to 0, 0 and 1/9.
        let values = &windows[1];
        let expected = [0.462, 0.558, 0.660];
        for (value, expected) in values.iter().zip(expected) {
            assert!((value - expected).abs() < 0.112, "{values:?}");
        }
        assert!((values[0] - expected[0]).abs() < 1e-6, "{values:?}");
        // The instant samples carry the full ±1.
        assert!(
            instant_windows[1]
                .iter()
                .zip(expected)
                .all(|(value, expected)| (value - expected).abs() > 0.8),
            "{:?}",
            instant_windows[1]
        );
    }

    #[test]
    fn a_nan_frame_between_bin_mean_samples_skips_its_phase() {
        let spec = FeatureSpec {
            sampling: Sampling::BinMean,
            ..spec()
        };
        let mut line = DelayLine::new(&spec).unwrap();
        let mut outcomes = Vec::new();
        for step in 0..140 {
            let mut frame = frame(step, 4);
            // One NaN frame at 0.6 s + 12 ms, between the sample instants of phase 1.
            if step == 51 {
                frame.imu.angles.pitch = f32::NAN;
            }
            if let Some(window) = line.push(&frame) {
                outcomes.push(matches!(window.content, WindowContent::Features(_)));
            }
        }
        assert_eq!(line.skipped_not_finite(), 1, "{outcomes:?}");
        assert_eq!(outcomes.get(1), Some(&false), "{outcomes:?}");
        assert!(outcomes.iter().skip(2).all(|ok| *ok), "{outcomes:?}");
    }
    #[test]
    fn the_peak_angular_rate_is_that_of_the_phase_s_own_frames() {
        let mut line = DelayLine::new(&spec()).unwrap();
        let mut peaks = Vec::new();
        for step in 0..140 {
            let mut frame = frame(step, 4);
            // A 3-4-5 spike in phase 1 (0.4-0.8 s), a small steady rate elsewhere.
            if step == 50 {
                frame.imu.gyroscope.x = 3.0;
                frame.imu.gyroscope.y = -4.0;
            } else {
                frame.imu.gyroscope.x = 0.1;
            }
            if let Some(window) = line.push(&frame) {
                peaks.push(window.peak_angular_rate);
            }
        }
        assert_eq!(peaks.len(), 4, "{peaks:?}");
        assert!((peaks[1] - 5.0).abs() < 1e-6, "{peaks:?}");
        for peak in [peaks[0], peaks[2], peaks[3]] {
            assert!((peak - 0.1).abs() < 1e-6, "{peaks:?}");
        }
    }
}
