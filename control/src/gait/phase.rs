//! Gait phases: a walk period divided into `phase_count` equal phases (32 in the TDSM paper), so the
//! station's per-phase classifiers can be aligned with the body's motion.

use protocol::WalkPhase;

/// The phase at `position` (0..1 through the period) of period number `cycle`.
///
/// Out-of-range positions wrap, and a `phase_count` of 0 is treated as 1, so this never fails.
pub fn phase_at(cycle: u64, position: f64, phase_count: u16) -> WalkPhase {
    let count = phase_count.max(1);
    let position = if position.is_finite() {
        position.rem_euclid(1.0)
    } else {
        0.0
    };
    let scaled = position * f64::from(count);
    let index = (scaled.floor() as u16).min(count - 1);
    let fraction = (scaled - f64::from(index)).clamp(0.0, 1.0);
    WalkPhase {
        cycle,
        index,
        phase_count: count,
        fraction: fraction as f32,
    }
}

/// Where a phase lies in its period, 0..1: the inverse of [`phase_at`].
pub fn position_of(phase: &WalkPhase) -> f64 {
    let count = f64::from(phase.phase_count.max(1));
    ((f64::from(phase.index) + f64::from(phase.fraction)) / count).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_period_splits_into_equal_phases() {
        // 12.8 s in 32 phases: one every 0.4 s.
        let phase = phase_at(3, 4.5 / 12.8, 32);
        assert_eq!((phase.cycle, phase.index, phase.phase_count), (3, 11, 32));
        assert!((phase.fraction - 0.25).abs() < 1e-5);
        assert_eq!(phase_at(0, 0.0, 32).index, 0);
        assert_eq!(phase_at(0, 0.999_999_9, 32).index, 31);
        assert_eq!(phase_at(0, 1.25, 4).index, 1);
        assert_eq!(phase_at(0, f64::NAN, 0).phase_count, 1);
        assert!((position_of(&phase) - 4.5 / 12.8).abs() < 1e-6);
    }
}
