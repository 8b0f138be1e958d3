//! The pose panel: side-view and front-view stick figures of the measured legs and torso, drawn with
//! braille on two canvases from [`crate::ui::kinematics`]. The left leg is cyan, the right magenta.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Color;
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::Block;
use ratatui::widgets::canvas::{Canvas, Context, Line as CanvasLine};

use super::fit::ellipsize;
use super::style::DIM_STYLE;
use crate::ui::kinematics::{LegFigure, Point, StickFigure, stick_figure};
use crate::ui::snapshot::UiSnapshot;

const LEFT_COLOUR: Color = Color::Cyan;
const RIGHT_COLOUR: Color = Color::Magenta;
const TORSO_COLOUR: Color = Color::White;
const GROUND_COLOUR: Color = Color::DarkGray;
const VERTICAL: [f64; 2] = [-0.27, 0.23];
/// The narrowest horizontal half-range, so a tall thin canvas still shows the hips and feet.
const MINIMUM_HALF_WIDTH: f64 = 0.15;

#[derive(Clone, Copy)]
enum View {
    Side,
    Front,
}

fn project(view: View, point: Point) -> (f64, f64) {
    match view {
        View::Side => point.side(),
        View::Front => point.front(),
    }
}

fn segment(context: &mut Context, view: View, from: Point, to: Point, colour: Color) {
    let (x1, y1) = project(view, from);
    let (x2, y2) = project(view, to);
    context.draw(&CanvasLine::new(x1, y1, x2, y2, colour));
}

fn leg(context: &mut Context, view: View, leg: &LegFigure, colour: Color) {
    segment(context, view, leg.hip, leg.knee, colour);
    segment(context, view, leg.knee, leg.ankle, colour);
    segment(context, view, leg.ankle, leg.sole, colour);
    segment(context, view, leg.heel, leg.toe, colour);
}

fn draw(context: &mut Context, view: View, figure: &StickFigure, horizontal: [f64; 2]) {
    let pelvis = Point::default();
    segment(context, view, pelvis, figure.neck, TORSO_COLOUR);
    segment(context, view, figure.left.hip, figure.right.hip, TORSO_COLOUR);
    let lowest = figure.left.sole.z.min(figure.right.sole.z).max(VERTICAL[0]);
    context.draw(&CanvasLine::new(
        horizontal[0],
        lowest,
        horizontal[1],
        lowest,
        GROUND_COLOUR,
    ));
    // Right leg first and left over it: seen from the left side the left leg is the near one.
    leg(context, view, &figure.right, RIGHT_COLOUR);
    leg(context, view, &figure.left, LEFT_COLOUR);
    let label = match view {
        View::Side => "side",
        View::Front => "front",
    };
    context.print(horizontal[0], VERTICAL[1], Span::styled(label, DIM_STYLE));
}

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, snapshot: &UiSnapshot) {
    let pose = &snapshot.pose;
    let title = format!(
        " Pose roll {:+.1}° pitch {:+.1}° ",
        pose.torso.roll.to_degrees(),
        pose.torso.pitch.to_degrees()
    );
    let block = Block::bordered().title(ellipsize(&title, usize::from(area.width.saturating_sub(2))));
    let inner = block.inner(area);
    if !pose.measured {
        // Before the first frame there is no pose: a standing figure here would be made up.
        let block = Block::bordered().title(" Pose ");
        let inner = block.inner(area);
        frame.render_widget(block, area);
        frame.render_widget(
            ratatui::widgets::Paragraph::new(Span::styled("no pose from the robot yet", DIM_STYLE))
                .wrap(ratatui::widgets::Wrap { trim: true }),
            inner,
        );
        return;
    }
    frame.render_widget(block, area);
    let figure = stick_figure(pose);
    let [side, front] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(inner);
    for (view, view_area) in [(View::Side, side), (View::Front, front)] {
        let horizontal = horizontal_bounds(view_area);
        let canvas = Canvas::default()
            .marker(Marker::Braille)
            .x_bounds(horizontal)
            .y_bounds(VERTICAL)
            .paint(move |context| draw(context, view, &figure, horizontal));
        frame.render_widget(canvas, view_area);
    }
}

/// Horizontal bounds with the same metres per braille dot as the vertical ones (a dot is half a cell wide
/// and a quarter of a cell high, and a cell is about twice as high as wide), so the figure is not stretched.
fn horizontal_bounds(area: Rect) -> [f64; 2] {
    let dots_high = f64::from(area.height.max(1)) * 4.0;
    let dots_wide = f64::from(area.width.max(1)) * 2.0;
    let half = ((VERTICAL[1] - VERTICAL[0]) / dots_high * dots_wide / 2.0).max(MINIMUM_HALF_WIDTH);
    [-half, half]
}
