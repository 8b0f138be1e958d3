//! The timeline PNG of `station run --plot FILE`: over distance walked, the terrain under the stance foot,
//! every slot's estimate and its confidence, the decision, the gait the agent ran, and the fall.
//!
//! Terrain is drawn on three lanes (uphill above flat above downhill). Each series sits a little off its
//! lane so that all four stay visible where they agree: the truth is the black step line, the decision the
//! blue line, the gait the green line, and each slot's estimate a dot whose shade is its confidence. The
//! lower panel plots the confidence itself, so confidently wrong slots (what the decider must outlast)
//! stand out.

use std::path::Path;

use control::tdsm::Terrain;
use plotters::prelude::*;
use protocol::GaitTag;
use session::lockstep::walk::{SlotRecord, WalkSummary};

use crate::plot::{FAMILY, PlotError, ensure_font};

/// Room right of both panels for the legend, px.
const LEGEND_WIDTH: u32 = 340;

const TRUTH: RGBColor = RGBColor(0, 0, 0);
const DECISION: RGBColor = RGBColor(31, 119, 180);
const GAIT: RGBColor = RGBColor(44, 160, 44);
const ESTIMATE: RGBColor = RGBColor(255, 127, 14);
const WRONG: RGBColor = RGBColor(214, 39, 40);

fn lane(terrain: Terrain) -> f64 {
    match terrain {
        Terrain::Uphill => 1.0,
        Terrain::Flat => 0.0,
        Terrain::Downhill => -1.0,
    }
}

fn gait_lane(gait: GaitTag) -> Option<f64> {
    match gait {
        GaitTag::Uphill => Some(1.0),
        GaitTag::Flat => Some(0.0),
        GaitTag::Downhill => Some(-1.0),
        GaitTag::None | GaitTag::Custom => None,
    }
}

fn drawing(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |message| PlotError::Drawing {
        path: path.to_owned(),
        message,
    }
}

/// Draw `summary`'s timeline to `path`, titled `title`.
pub fn write_timeline_png(path: &Path, title: &str, summary: &WalkSummary) -> Result<(), PlotError> {
    let slots: &[SlotRecord] = &summary.timeline;
    if slots.is_empty() {
        return Err(PlotError::Empty {
            path: path.to_owned(),
            what: "the run's classified slots (was recognition on?)".to_owned(),
        });
    }
    if let Some(bad) = slots
        .iter()
        .flat_map(|slot| [slot.distance_m, slot.confidence])
        .find(|value| !value.is_finite())
    {
        return Err(PlotError::NonFinite {
            path: path.to_owned(),
            what: "the timeline".to_owned(),
            value: bad,
        });
    }
    ensure_font(path)?;
    let error = drawing(path);
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| error(e.to_string()))?;
    let root = root
        .titled(title, (FAMILY, 22))
        .map_err(|e| error(e.to_string()))?;
    let (upper, lower) = root.split_vertically(470);
    let last = slots.last().map_or(1.0, |slot| slot.distance_m);
    let first = slots.first().map_or(0.0, |slot| slot.distance_m);
    let x_range = first.min(0.0)..(last.max(first + 0.01) * 1.02);

    let mut chart = ChartBuilder::on(&upper)
        .margin(10)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(30)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.clone(), -1.5..1.5)
        .map_err(|e| error(e.to_string()))?;
    chart
        .configure_mesh()
        .y_labels(3)
        .y_label_formatter(&|y: &f64| match y.round() as i64 {
            1 => "uphill".into(),
            0 => "flat".into(),
            -1 => "downhill".into(),
            _ => String::new(),
        })
        .x_desc("distance walked (m)")
        .label_style((FAMILY, 14))
        .draw()
        .map_err(|e| error(e.to_string()))?;
    let step_line = |offset: f64, value: &dyn Fn(&SlotRecord) -> Option<f64>| {
        let mut points = Vec::with_capacity(2 * slots.len());
        let mut previous: Option<f64> = None;
        for slot in slots {
            if let Some(y) = value(slot) {
                if let Some(before) = previous
                    && before != y
                {
                    points.push((slot.distance_m, before + offset));
                }
                points.push((slot.distance_m, y + offset));
                previous = Some(y);
            }
        }
        points
    };
    let truth = step_line(0.0, &|slot| Some(lane(slot.actual)));
    chart
        .draw_series(LineSeries::new(truth, TRUTH.stroke_width(3)))
        .map_err(|e| error(e.to_string()))?
        .label("truth (stance foot)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], TRUTH.stroke_width(3)));
    chart
        .draw_series(slots.iter().map(|slot| {
            let colour = if slot.estimate == slot.actual {
                ESTIMATE
            } else {
                WRONG
            };
            let shade = 0.2 + 0.8 * slot.confidence.clamp(0.0, 1.0);
            Circle::new(
                (slot.distance_m, lane(slot.estimate) + 0.2),
                2,
                colour.mix(shade).filled(),
            )
        }))
        .map_err(|e| error(e.to_string()))?
        .label("slot estimate (red: wrong; shade: confidence)")
        .legend(|(x, y)| Circle::new((x + 9, y), 3, ESTIMATE.filled()));
    let decision = step_line(-0.12, &|slot| Some(lane(slot.decision)));
    chart
        .draw_series(LineSeries::new(decision, DECISION.stroke_width(2)))
        .map_err(|e| error(e.to_string()))?
        .label("decision")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], DECISION.stroke_width(2)));
    let gait = step_line(-0.24, &|slot| gait_lane(slot.gait));
    chart
        .draw_series(LineSeries::new(gait, GAIT.stroke_width(2)))
        .map_err(|e| error(e.to_string()))?
        .label("active gait")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], GAIT.stroke_width(2)));
    if summary.fell {
        let at = last;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(at, -1.5), (at, 1.5)],
                WRONG.stroke_width(3),
            )))
            .map_err(|e| error(e.to_string()))?
            .label(format!(
                "fall at {:.1} s",
                summary.fall_time_s.unwrap_or(summary.duration_s)
            ))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], WRONG.stroke_width(3)));
    }
    // The legend goes in the strip right of the lanes, never over them (drawn on the panel itself:
    // plotters' own legend box is clipped to the plotting area).
    let (panel_width, _) = upper.dim_in_pixel();
    let left = panel_width.saturating_sub(LEGEND_WIDTH) as i32 + 12;
    let mut entries: Vec<(String, RGBColor, bool)> = vec![
        ("truth (stance foot)".to_owned(), TRUTH, true),
        (
            "slot estimate (red: wrong; shade: confidence)".to_owned(),
            ESTIMATE,
            false,
        ),
        ("decision".to_owned(), DECISION, true),
        ("active gait".to_owned(), GAIT, true),
    ];
    if summary.fell {
        entries.push((
            format!(
                "fall at {:.1} s",
                summary.fall_time_s.unwrap_or(summary.duration_s)
            ),
            WRONG,
            true,
        ));
    }
    for (row, (label, colour, line)) in entries.into_iter().enumerate() {
        let y = 30 + 22 * row as i32;
        if line {
            upper
                .draw(&PathElement::new(
                    vec![(left, y), (left + 20, y)],
                    colour.stroke_width(3),
                ))
                .map_err(|e| error(e.to_string()))?;
        } else {
            upper
                .draw(&Circle::new((left + 10, y), 4, colour.filled()))
                .map_err(|e| error(e.to_string()))?;
        }
        upper
            .draw(&Text::new(label, (left + 28, y - 7), (FAMILY, 13)))
            .map_err(|e| error(e.to_string()))?;
    }

    let mut confidence = ChartBuilder::on(&lower)
        .margin(10)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(36)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range, 0.0..1.05)
        .map_err(|e| error(e.to_string()))?;
    confidence
        .configure_mesh()
        .x_desc("distance walked (m)")
        .y_desc("slot confidence")
        .label_style((FAMILY, 13))
        .draw()
        .map_err(|e| error(e.to_string()))?;
    confidence
        .draw_series(slots.iter().map(|slot| {
            let colour = if slot.estimate == slot.actual {
                ESTIMATE
            } else {
                WRONG
            };
            Circle::new((slot.distance_m, slot.confidence), 2, colour.filled())
        }))
        .map_err(|e| error(e.to_string()))?;
    root.present().map_err(|e| error(e.to_string()))
}
