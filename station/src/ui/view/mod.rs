//! [`view`]: the pure function that draws the whole screen from the UI's state and a snapshot. The
//! layout is a header, a banner, (in review) the timeline, six panels in two rows, and the key-hint bar;
//! dialogs go on top. Below 80×24 it draws only a "terminal too small" message.

mod events;
pub mod fit;
mod gait;
mod header;
pub mod hints;
mod imu;
mod joints;
mod overlay;
mod pad;
mod pose;
pub mod style;
mod terrain;
mod timeline;

use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::Paragraph;

use super::snapshot::UiSnapshot;
use super::state::UiState;

/// The smallest terminal the screen is laid out for.
pub const MINIMUM_WIDTH: u16 = 80;
/// The smallest terminal the screen is laid out for.
pub const MINIMUM_HEIGHT: u16 = 24;

fn too_small(frame: &mut Frame, area: Rect) {
    let lines = vec![
        Line::from("terminal too small").style(Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD)),
        Line::from(format!(
            "{}×{}, needs {MINIMUM_WIDTH}×{MINIMUM_HEIGHT}",
            area.width, area.height
        )),
    ];
    let middle = Rect {
        y: area.y + area.height.saturating_sub(2) / 2,
        height: area.height.min(2),
        ..area
    };
    frame.render_widget(Paragraph::new(lines).alignment(Alignment::Center), middle);
}

/// Draw the screen.
pub fn view(state: &UiState, snapshot: &UiSnapshot, frame: &mut Frame) {
    let area = frame.area();
    if area.width < MINIMUM_WIDTH || area.height < MINIMUM_HEIGHT {
        too_small(frame, area);
        if state.monochrome() {
            without_colour(frame.buffer_mut());
        }
        return;
    }
    let [header_area, banner_area, body, hints_area] = Layout::vertical([
        Constraint::Length(2),
        Constraint::Length(1),
        Constraint::Min(0),
        Constraint::Length(1),
    ])
    .areas(area);
    header::render_header(frame, header_area, state, snapshot);
    header::render_banner(frame, banner_area, state, snapshot);

    let body = match &snapshot.review {
        Some(review) => {
            let [timeline_area, rest] =
                Layout::vertical([Constraint::Length(5), Constraint::Min(0)]).areas(body);
            timeline::render(frame, timeline_area, review);
            rest
        }
        None => body,
    };
    let [top, bottom] = Layout::vertical([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(body);
    let thirds = [
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
    ];
    let [imu_area, terrain_area, gait_area] = Layout::horizontal(thirds).areas(top);
    // The events panel gets half the width: its lines are sentences, the pad and pose are drawings.
    let [pad_area, pose_area, events_area] = Layout::horizontal([
        Constraint::Ratio(1, 4),
        Constraint::Ratio(1, 4),
        Constraint::Ratio(1, 2),
    ])
    .areas(bottom);
    imu::render(frame, imu_area, state, snapshot);
    terrain::render(frame, terrain_area, snapshot);
    gait::render(frame, gait_area, snapshot);
    if state.joint_table() {
        let table = Rect {
            width: pad_area.width + pose_area.width,
            ..pad_area
        };
        joints::render(frame, table, snapshot);
    } else {
        pad::render(frame, pad_area, snapshot);
        pose::render(frame, pose_area, snapshot);
    }
    events::render(frame, events_area, state, snapshot);
    hints::render(frame, hints_area, state, snapshot);
    overlay::render(frame, area, state, snapshot);
    if state.monochrome() {
        without_colour(frame.buffer_mut());
    }
}

/// `NO_COLOR`: every colour goes; what had a coloured background (badges, banners, key caps) is shown
/// in reverse video instead, so it still stands out, and the symbols (✓ ▲ ✖) and words carry the level.
pub fn without_colour(buffer: &mut ratatui::buffer::Buffer) {
    for cell in buffer.content.iter_mut() {
        if cell.bg != Color::Reset {
            cell.modifier.insert(Modifier::REVERSED);
        }
        cell.fg = Color::Reset;
        cell.bg = Color::Reset;
    }
}
