//! Rendering cost of one full frame at 120×40 (target ≤ 2 ms), live and in review, into ratatui's
//! `TestBackend`: this measures the view and ratatui's buffer work, not the terminal's own output.

use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use station::ui::fixtures::{review_snapshot, walking_snapshot};
use station::ui::{KeyBindings, Observation, UiInput, UiSnapshot, UiState, update, view};

fn bench_frame(criterion: &mut Criterion, name: &str, snapshot: UiSnapshot) {
    let mut state = UiState::new(KeyBindings::default());
    update(
        &mut state,
        UiInput::Observe(Observation::from_snapshot(&snapshot)),
    );
    // TestBackend cannot fail: its error type is uninhabited.
    let Ok(mut terminal) = Terminal::new(TestBackend::new(120, 40));
    criterion.bench_function(name, |bencher| {
        bencher.iter(|| {
            // The terminal diff would skip unchanged cells; clearing makes every frame a full redraw.
            let _ = terminal.clear();
            let _ = terminal.draw(|frame| view(&state, &snapshot, frame));
        });
    });
}

fn render(criterion: &mut Criterion) {
    bench_frame(criterion, "render_120x40_live", walking_snapshot());
    bench_frame(criterion, "render_120x40_review", review_snapshot());
}

criterion_group!(benches, render);
criterion_main!(benches);
