//! The time-delay taps: turns the 83 Hz sensor-frame stream into one feature vector per classifier slot.
//!
//! Frames are sampled every `sample_period` of robot time into one ring of the last N samples. The walk
//! period is divided into the model's `slot_count` equal slots of time (its own grid, not the gait's
//! interpolation phases); when a slot ends, the ring's last N samples, oldest first, are handed to that
//! slot's network, whatever slot they were sampled in, as TDSM's time delays are (the paper classifies at
//! the end of every 0.4 s phase with the samples at t−2, t−1 and t). A sample is either the frame at the
//! sample instant or, with [`Sampling::BinMean`], the mean of the frames since the previous sample. When
//! the model knows its gait period, the stream's measured period is checked against it. Every buffer is
//! allocated when the line is built, so pushing frames allocates nothing.

use protocol::{GaitTag, SensorFrame, WalkPhase};

use super::features::{FeatureSpec, FeatureSpecError, Sampling, Signal};

/// Why a slot produced no feature vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// A sample in the window holds NaN or infinity.
    NotFinite,
    /// Fewer than N samples since walking started, or the slot began before the first frame seen.
    Incomplete,
    /// The stream's walk period is not the one the model was trained at (beyond
    /// [`PERIOD_TOLERANCE`]): the model's slots would fall on other parts of the step.
    PeriodMismatch {
        /// The period measured between two period starts of the stream, ns.
        stream_ns: u64,
        /// The model's gait period, ns.
        model_ns: u64,
    },
}

/// How far the stream's measured period may differ from the model's, as a fraction of the model's. The
/// agent's periods are whole numbers of 10 ms cycles and its frames are 12 ms apart, so one frame of
/// jitter on a 0.8 s period is 1.5 %.
pub const PERIOD_TOLERANCE: f64 = 0.05;

/// What a finished slot yielded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindowContent<'a> {
    /// K·N raw (unnormalised) values, oldest sample first, signals in spec order within a sample.
    Features(&'a [f64]),
    /// No usable window.
    Skipped(SkipReason),
}

/// A classifier slot that just ended, and its window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotWindow<'a> {
    /// Walk period the slot belongs to.
    pub cycle: u64,
    /// Slot index within the period, 0..slot_count.
    pub slot: u16,
    /// Gait the agent ran during the slot's last frame.
    pub gait: GaitTag,
    /// Robot time of the last frame of the slot, ns.
    pub end_time_ns: u64,
    /// The largest angular rate about the horizontal axes seen in any frame of the slot, √(GyrX² +
    /// GyrY²) in rad/s: a push or a stumble shows up here, whatever the feature spec reads.
    pub peak_angular_rate: f64,
    /// The features, or why there are none.
    pub content: WindowContent<'a>,
}

/// Slot-boundary bookkeeping for the slot in progress.
#[derive(Debug, Clone, Copy)]
struct SlotInProgress {
    cycle: u64,
    index: u16,
    seen_from_start: bool,
    last_time_ns: u64,
    gait: GaitTag,
    peak_angular_rate: f64,
}

/// The slot of the model's grid that a walk phase falls in. When the gait's phase count is a multiple of
/// the slot count the slots are whole groups of phases; otherwise the phase's position in the period
/// (index plus fraction) is mapped by time.
pub fn slot_of(phase: &WalkPhase, slot_count: u16) -> u16 {
    let phases = phase.phase_count.max(1);
    let slots = slot_count.max(1);
    if phases.is_multiple_of(slots) {
        return (phase.index / (phases / slots)).min(slots - 1);
    }
    let position = (f64::from(phase.index) + f64::from(phase.fraction).clamp(0.0, 1.0)) / f64::from(phases);
    // Truncation is the floor here: the position is non-negative.
    ((position * f64::from(slots)) as u16).min(slots - 1)
}

/// Samples a frame stream and emits one [`SlotWindow`] per finished slot.
#[derive(Debug, Clone)]
pub struct DelayLine {
    signals: Vec<Signal>,
    delays: usize,
    sample_period_ns: u64,
    sampling: Sampling,
    /// Per signal, the sum of the frames since the last sample ([`Sampling::BinMean`]).
    bin_sum: Vec<f64>,
    bin_frames: u32,
    slot_count: u16,
    /// The model's gait period, ns, when it knows it.
    model_period_ns: Option<u64>,
    /// The current walk period, the robot time of its first frame seen, and whether that frame began it.
    period_start: Option<(u64, u64, bool)>,
    /// The last period measured between two period starts, ns.
    measured_period_ns: Option<u64>,
    /// Ring of the last `delays` samples, each `signals.len()` wide.
    ring: Vec<f64>,
    ring_head: usize,
    ring_filled: usize,
    window: Vec<f64>,
    next_sample_ns: Option<u64>,
    slot: Option<SlotInProgress>,
    skipped_not_finite: u64,
}

/// A slot whose first frame seen lies later than this fraction into it was not observed from its start.
const LATE_START_FRACTION: f64 = 0.1;

impl DelayLine {
    /// A delay line for `spec`; fails if the spec is invalid.
    pub fn new(spec: &FeatureSpec) -> Result<DelayLine, FeatureSpecError> {
        spec.validate()?;
        let inputs = spec.input_count();
        let nanos = |duration: std::time::Duration| u64::try_from(duration.as_nanos()).unwrap_or(u64::MAX);
        Ok(DelayLine {
            signals: spec.signals.clone(),
            delays: spec.delays,
            sample_period_ns: nanos(spec.sample_period),
            sampling: spec.sampling,
            bin_sum: vec![0.0; spec.signals.len()],
            bin_frames: 0,
            slot_count: spec.slot_count,
            model_period_ns: spec.gait_period.map(nanos),
            period_start: None,
            measured_period_ns: None,
            ring: vec![0.0; inputs],
            ring_head: 0,
            ring_filled: 0,
            window: vec![0.0; inputs],
            next_sample_ns: None,
            slot: None,
            skipped_not_finite: 0,
        })
    }

    /// Slots skipped so far because a sample was NaN or infinite.
    pub fn skipped_not_finite(&self) -> u64 {
        self.skipped_not_finite
    }

    /// The stream's walk period as last measured between two period starts, ns.
    pub fn measured_period_ns(&self) -> Option<u64> {
        self.measured_period_ns
    }

    /// Forget everything: the next slot starts a new window.
    pub fn reset(&mut self) {
        self.ring_head = 0;
        self.ring_filled = 0;
        self.next_sample_ns = None;
        self.slot = None;
        self.period_start = None;
        self.measured_period_ns = None;
        self.bin_sum.iter_mut().for_each(|sum| *sum = 0.0);
        self.bin_frames = 0;
    }

    /// Feed one frame. Returns the window of the slot that ended just before this frame, if one did.
    pub fn push(&mut self, frame: &SensorFrame) -> Option<SlotWindow<'_>> {
        let Some(walk) = frame.phase else {
            // Not walking: windows must not straddle a stop.
            self.reset();
            return None;
        };
        if self
            .slot
            .is_some_and(|slot| frame.robot_time_ns < slot.last_time_ns)
        {
            // The robot clock went backwards: a restarted agent.
            self.reset();
        }
        self.measure_period(frame.robot_time_ns, &walk);
        let index = slot_of(&walk, self.slot_count);
        let finished = match self.slot {
            Some(slot) if (slot.cycle, slot.index) != (walk.cycle, index) => Some(slot),
            _ => None,
        };
        let content = finished.map(|slot| self.close_window(&slot));
        let seen_from_start = match (self.slot, finished) {
            (None, _) => fraction_into_slot(&walk, self.slot_count) <= LATE_START_FRACTION,
            (Some(_), Some(_)) => true,
            (Some(slot), None) => slot.seen_from_start,
        };
        let gyroscope = &frame.imu.gyroscope;
        let angular_rate = f64::from(gyroscope.x).hypot(f64::from(gyroscope.y));
        // f64::max ignores a NaN reading: the slot's features decide whether a NaN skips it.
        let peak_angular_rate = match (self.slot, finished) {
            (Some(slot), None) => slot.peak_angular_rate.max(angular_rate),
            _ => 0.0_f64.max(angular_rate),
        };
        self.slot = Some(SlotInProgress {
            cycle: walk.cycle,
            index,
            seen_from_start,
            last_time_ns: frame.robot_time_ns,
            gait: frame.agent.gait,
            peak_angular_rate,
        });
        self.sample(frame);
        let (slot, content) = (finished?, content?);
        let content = match content {
            Ok(()) => WindowContent::Features(&self.window),
            Err(reason) => WindowContent::Skipped(reason),
        };
        Some(SlotWindow {
            cycle: slot.cycle,
            slot: slot.index,
            gait: slot.gait,
            end_time_ns: slot.last_time_ns,
            peak_angular_rate: slot.peak_angular_rate,
            content,
        })
    }

    /// Time the stream's walk periods: the robot time between the first frames of two consecutive periods.
    fn measure_period(&mut self, now: u64, walk: &WalkPhase) {
        match self.period_start {
            Some((cycle, _, _)) if cycle == walk.cycle => {}
            Some((cycle, start, from_start)) if walk.cycle == cycle + 1 => {
                // A period joined part-way through is not a period: only time whole ones.
                if from_start {
                    self.measured_period_ns = Some(now.saturating_sub(start));
                }
                self.period_start = Some((walk.cycle, now, true));
            }
            _ => {
                // The first period seen, or a jump: time from the next period start.
                self.measured_period_ns = None;
                let from_start = walk.index == 0 && f64::from(walk.fraction) <= LATE_START_FRACTION;
                self.period_start = Some((walk.cycle, now, from_start));
            }
        }
    }

    /// Copy the ring into the window buffer, oldest sample first, and check it.
    fn close_window(&mut self, slot: &SlotInProgress) -> Result<(), SkipReason> {
        if let (Some(model_ns), Some(stream_ns)) = (self.model_period_ns, self.measured_period_ns) {
            let difference = stream_ns.abs_diff(model_ns) as f64;
            if difference > PERIOD_TOLERANCE * model_ns as f64 {
                return Err(SkipReason::PeriodMismatch { stream_ns, model_ns });
            }
        }
        if !slot.seen_from_start || self.ring_filled < self.delays {
            return Err(SkipReason::Incomplete);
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

/// How far into its slot a walk phase lies, 0..1: whether the first frame seen opened its slot.
fn fraction_into_slot(walk: &WalkPhase, slot_count: u16) -> f64 {
    let position = (f64::from(walk.index) + f64::from(walk.fraction).clamp(0.0, 1.0))
        / f64::from(walk.phase_count.max(1))
        * f64::from(slot_count.max(1));
    position - position.floor()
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
            slot_count: 4,
            gait_period: None,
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
                windows.push((window.cycle, window.slot, values.to_vec()));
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
    fn a_stream_with_more_phases_than_slots_is_grouped_into_the_model_s_slots() {
        // 8 phases of 0.2 s per period against a 4-slot model: one window every other phase.
        let mut line = DelayLine::new(&spec()).unwrap();
        let mut slots = Vec::new();
        for step in 0..300 {
            if let Some(window) = line.push(&frame_with_phase_length(step, 8, 200_000_000)) {
                assert!(matches!(window.content, WindowContent::Features(_)), "{window:?}");
                slots.push(window.slot);
            }
        }
        assert_eq!(slots[..6], [0, 1, 2, 3, 0, 1], "{slots:?}");
    }

    #[test]
    fn slots_map_by_time_when_the_phase_count_is_not_a_multiple() {
        let phase = |index, fraction| WalkPhase {
            cycle: 0,
            index,
            phase_count: 3,
            fraction,
        };
        // Three phases onto two slots: the boundary is half-way through phase 1.
        assert_eq!(slot_of(&phase(0, 0.9), 2), 0);
        assert_eq!(slot_of(&phase(1, 0.4), 2), 0);
        assert_eq!(slot_of(&phase(1, 0.6), 2), 1);
        assert_eq!(slot_of(&phase(2, 1.0), 2), 1);
    }

    #[test]
    fn a_stream_at_another_period_than_the_model_s_is_reported() {
        let spec = FeatureSpec {
            gait_period: Some(Duration::from_millis(3_200)),
            ..spec()
        };
        let mut line = DelayLine::new(&spec).unwrap();
        let mut reasons = Vec::new();
        for step in 0..400 {
            // 0.2 s phases, 4 per period: a 0.8 s period against the model's 3.2 s.
            if let Some(window) = line.push(&frame_with_phase_length(step, 4, 200_000_000))
                && let WindowContent::Skipped(reason) = window.content
            {
                reasons.push(reason);
            }
        }
        assert!(
            reasons.contains(&SkipReason::PeriodMismatch {
                stream_ns: 804_000_000,
                model_ns: 3_200_000_000,
            }) || reasons.iter().any(|reason| matches!(
                reason,
                SkipReason::PeriodMismatch { stream_ns, model_ns: 3_200_000_000 }
                    if stream_ns.abs_diff(800_000_000) <= 12_000_000
            )),
            "{reasons:?}"
        );
        // The matching period classifies.
        let spec = FeatureSpec {
            gait_period: Some(Duration::from_millis(800)),
            ..spec
        };
        let mut line = DelayLine::new(&spec).unwrap();
        let mut classified = 0;
        for step in 0..400 {
            if let Some(window) = line.push(&frame_with_phase_length(step, 4, 200_000_000))
                && matches!(window.content, WindowContent::Features(_))
            {
                classified += 1;
            }
        }
        assert!(classified > 15, "{classified}");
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
    fn windows_cross_slot_boundaries_when_slots_are_shorter_than_the_window() {
        // A 0.8 s walk in 16 phases of 50 ms onto 8 slots of 0.1 s, with 9 samples 25 ms apart: each
        // window spans 0.2 s, two slots, and ends at its own slot's end.
        let spec = FeatureSpec {
            delays: 9,
            sample_period: Duration::from_millis(25),
            slot_count: 8,
            gait_period: Some(Duration::from_millis(800)),
            ..spec()
        };
        let mut line = DelayLine::new(&spec).unwrap();
        let mut windows = Vec::new();
        for step in 0..300 {
            if let Some(window) = line.push(&frame_with_phase_length(step, 16, 50_000_000))
                && let WindowContent::Features(values) = window.content
            {
                windows.push((window.slot, window.end_time_ns, values.to_vec()));
            }
        }
        assert!(windows.len() > 20, "{}", windows.len());
        for (slot, end_ns, values) in &windows {
            assert_eq!(values.len(), 9);
            assert!(values.windows(2).all(|pair| pair[0] < pair[1]), "{values:?}");
            let end = *end_ns as f64 * 1e-9;
            // The newest sample is the slot's last sample instant, at most one sample period before its end.
            assert!(end - values[8] < 0.025 + 1e-9, "slot {slot}: {end} {values:?}");
            // The oldest is about 0.2 s older: samples from earlier slots are in the window.
            assert!(
                (values[8] - values[0] - 0.2).abs() < 0.013,
                "slot {slot}: {values:?}"
            );
        }
        let slots: Vec<u16> = windows.iter().map(|(slot, _, _)| *slot).collect();
        assert!(
            slots.windows(2).all(|pair| (pair[0] + 1) % 8 == pair[1]),
            "{slots:?}"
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
