//! Turning per-bin means into a table a robot can use: filling the bins no demonstration reached, and
//! smoothing so that no sudden jump reaches the joints.
//!
//! Empty bins are filled by one rule that stays continuous everywhere:
//! - an empty run with data on both sides and at most `2 × reach` bins long is bridged by a straight line
//!   between the two neighbouring means;
//! - otherwise each side's mean fades linearly to zero over `reach` bins, so far from any data the
//!   correction is zero (what the robot was never shown, it does not guess) and near the data it does not
//!   step.

/// Fill the empty (`None`) bins as the module describes. With no data at all the table is all zeros.
pub fn fill_empty_bins(bins: &[Option<f32>], reach: usize) -> Vec<f32> {
    let count = bins.len();
    let mut filled = vec![0.0_f32; count];
    let mut previous: Option<(usize, f32)> = None;
    let mut index = 0;
    while index < count {
        if let Some(mean) = bins[index] {
            filled[index] = mean;
            previous = Some((index, mean));
            index += 1;
            continue;
        }
        let run_end = (index..count).find(|&next| bins[next].is_some());
        let next = run_end.and_then(|end| bins[end].map(|mean| (end, mean)));
        let stop = run_end.unwrap_or(count);
        match (previous, next) {
            (Some((below, low)), Some((above, high))) if above - below <= 2 * reach + 1 => {
                for (position, slot) in filled.iter_mut().enumerate().take(stop).skip(index) {
                    let fraction = (position - below) as f32 / (above - below) as f32;
                    *slot = low + (high - low) * fraction;
                }
            }
            _ => {
                for (position, slot) in filled.iter_mut().enumerate().take(stop).skip(index) {
                    let mut value = 0.0;
                    if let Some((below, low)) = previous {
                        value += low * fade(position - below, reach);
                    }
                    if let Some((above, high)) = next {
                        value += high * fade(above - position, reach);
                    }
                    *slot = value;
                }
            }
        }
        index = stop;
    }
    filled
}

fn fade(distance: usize, reach: usize) -> f32 {
    (1.0 - distance as f32 / (reach as f32 + 1.0)).max(0.0)
}

/// Centred moving average over `window` bins (shrinking at the ends). Smoothing over w bins turns a step
/// of height h into a ramp of steps h / w.
pub fn smooth_table(values: &[f32], window: usize) -> Vec<f32> {
    let half = window / 2;
    (0..values.len())
        .map(|index| {
            let start = index.saturating_sub(half);
            let end = (index + half + 1).min(values.len());
            let slice = &values[start..end];
            let sum: f64 = slice.iter().map(|&value| f64::from(value)).sum();
            (sum / slice.len() as f64) as f32
        })
        .collect()
}

/// The largest difference between neighbouring bins: how big a jump the table can put on a joint when the
/// reading crosses one bin.
pub fn largest_step(values: &[f32]) -> f32 {
    values
        .windows(2)
        .map(|pair| (pair[1] - pair[0]).abs())
        .fold(0.0, f32::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bridges_short_gaps_and_fades_long_ones() {
        let mut bins = vec![None; 40];
        bins[10] = Some(1.0);
        bins[13] = Some(4.0);
        bins[30] = Some(-2.0);
        let filled = fill_empty_bins(&bins, 2);
        assert_eq!(&filled[10..14], &[1.0, 2.0, 3.0, 4.0]);
        // Fades: 2 bins of reach means thirds.
        assert!((filled[9] - 2.0 / 3.0).abs() < 1e-6);
        assert!((filled[8] - 1.0 / 3.0).abs() < 1e-6);
        assert_eq!(filled[7], 0.0);
        assert_eq!(filled[0], 0.0);
        assert_eq!(filled[20], 0.0);
        assert!((filled[28] + 2.0 / 3.0).abs() < 1e-6);
        assert!((filled[31] + 4.0 / 3.0).abs() < 1e-6);
        assert_eq!(filled[39], 0.0);
        assert_eq!(fill_empty_bins(&[None, None], 3), vec![0.0, 0.0]);
    }

    #[test]
    fn smoothing_spreads_a_step() {
        let mut step = vec![0.0; 20];
        for value in &mut step[10..] {
            *value = 1.0;
        }
        let smoothed = smooth_table(&step, 5);
        assert!((largest_step(&smoothed) - 0.2).abs() < 1e-6);
        assert_eq!(smoothed[0], 0.0);
        assert_eq!(smoothed[19], 1.0);
        assert_eq!(smooth_table(&step, 1), step);
    }
}
