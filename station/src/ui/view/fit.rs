//! Text that fits: no line on screen is cut mid-word without a mark. A line too long for its area ends
//! in `…` ([`fit_line`]); a header or hint bar built of segments drops its least important segments
//! whole before it cuts anything ([`fit_segments`]). Widths are counted in terminal columns as ratatui
//! counts them (`Span::width`).

use ratatui::text::{Line, Span};

/// Terminal columns of a text, as ratatui counts them.
fn columns(text: &str) -> usize {
    Span::raw(text).width()
}

/// The mark a shortened text ends with.
pub const ELLIPSIS: &str = "…";

/// `text` in at most `width` columns: unchanged if it fits, else cut and ended with `…`, at a word
/// boundary when one is near the end (so a word is not left half shown where a whole one fits).
pub fn ellipsize(text: &str, width: usize) -> String {
    if columns(text) <= width {
        return text.to_owned();
    }
    if width == 0 {
        return String::new();
    }
    let room = width - 1;
    let mut kept = String::new();
    let mut used = 0;
    for character in text.chars() {
        let mut buffer = [0u8; 4];
        let wide = columns(character.encode_utf8(&mut buffer));
        if used + wide > room {
            break;
        }
        kept.push(character);
        used += wide;
    }
    // Back up to the last space if it keeps at least two thirds of the room.
    if let Some(space) = kept.rfind(' ')
        && columns(&kept[..space]) * 3 >= room * 2
    {
        kept.truncate(space);
    }
    let trimmed = kept.trim_end();
    format!("{trimmed}{ELLIPSIS}")
}

/// A line in at most `width` columns: whole spans while they fit, then the first span that does not,
/// shortened with [`ellipsize`] in its own style.
pub fn fit_line<'a>(line: Line<'a>, width: usize) -> Line<'a> {
    if line.width() <= width {
        return line;
    }
    let style = line.style;
    let alignment = line.alignment;
    let mut spans = Vec::with_capacity(line.spans.len());
    let mut used = 0;
    for span in line.spans {
        let span_width = span.width();
        if used + span_width <= width.saturating_sub(1) {
            used += span_width;
            spans.push(span);
            continue;
        }
        let room = width - used;
        let shortened = ellipsize(&span.content, room);
        spans.push(Span::styled(shortened, span.style));
        break;
    }
    let mut fitted = Line::from(spans).style(style);
    fitted.alignment = alignment;
    fitted
}

/// Every line fitted to `width` ([`fit_line`]).
pub fn fit_lines<'a>(lines: Vec<Line<'a>>, width: u16) -> Vec<Line<'a>> {
    lines
        .into_iter()
        .map(|line| fit_line(line, usize::from(width)))
        .collect()
}

/// `text` broken into lines of at most `width` columns at spaces; a word longer than a line is broken
/// where the line ends. Never returns an empty list.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let width = width.max(1);
    let mut lines = Vec::new();
    let mut current = String::new();
    for word in text.split(' ') {
        let mut word = word.to_owned();
        loop {
            let gap = usize::from(!current.is_empty());
            if columns(&current) + gap + columns(&word) <= width {
                if gap == 1 {
                    current.push(' ');
                }
                current.push_str(&word);
                break;
            }
            if !current.is_empty() {
                lines.push(std::mem::take(&mut current));
                continue;
            }
            // A word wider than the line: break it where the line ends.
            let mut head = String::new();
            let mut rest = String::new();
            for character in word.chars() {
                let mut buffer = [0u8; 4];
                if rest.is_empty() && columns(&head) + columns(character.encode_utf8(&mut buffer)) <= width {
                    head.push(character);
                } else {
                    rest.push(character);
                }
            }
            if head.is_empty() {
                // Not even one character fits: keep it whole rather than loop.
                current = word;
                break;
            }
            lines.push(head);
            word = rest;
        }
    }
    lines.push(current);
    lines
}

/// A piece of a header line: its spans, and how readily it is dropped when the line is too narrow
/// (0 is never dropped; higher numbers go first).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// What it shows.
    pub spans: Vec<Span<'static>>,
    /// 0 stays; the highest number is dropped first.
    pub drop_order: u8,
}

impl Segment {
    /// A segment that is dropped in `drop_order` (0: never).
    pub fn new(drop_order: u8, spans: Vec<Span<'static>>) -> Segment {
        Segment { spans, drop_order }
    }

    fn width(&self) -> usize {
        self.spans.iter().map(Span::width).sum()
    }
}

/// Segments in their order on one line, separated by `separator`, dropping whole segments (the highest
/// drop order first) until the rest fits `width`; if even the segments that are never dropped do not
/// fit, the line is ended with `…` ([`fit_line`]).
pub fn fit_segments(mut segments: Vec<Segment>, separator: &'static str, width: usize) -> Line<'static> {
    let total = |segments: &[Segment]| {
        let gaps = segments.len().saturating_sub(1) * columns(separator);
        segments.iter().map(Segment::width).sum::<usize>() + gaps
    };
    while total(&segments) > width {
        let Some((index, _)) = segments
            .iter()
            .enumerate()
            .filter(|(_, segment)| segment.drop_order > 0)
            .max_by_key(|(index, segment)| (segment.drop_order, *index))
        else {
            break;
        };
        segments.remove(index);
    }
    let mut spans = Vec::new();
    for (index, segment) in segments.into_iter().enumerate() {
        if index > 0 {
            spans.push(Span::raw(separator));
        }
        spans.extend(segment.spans);
    }
    fit_line(Line::from(spans), width)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_text_ends_in_an_ellipsis_at_a_word_boundary() {
        assert_eq!(ellipsize("short", 10), "short");
        assert_eq!(ellipsize("gait flat→uphill terrain 88%", 20), "gait flat→uphill…");
        assert_eq!(ellipsize("abcdefghij", 5), "abcd…");
        assert_eq!(ellipsize("abc", 0), "");
        assert!(columns(&ellipsize("a very long sentence indeed", 12)) <= 12);
    }

    #[test]
    fn a_line_keeps_whole_spans_then_shortens_one() {
        let line = Line::from(vec![Span::raw("estimate "), Span::raw("UPHILL 92% and more")]);
        let fitted = fit_line(line, 16);
        assert_eq!(fitted.to_string(), "estimate UPHILL…");
        assert!(fitted.width() <= 16);
    }

    #[test]
    fn wrapping_breaks_at_spaces_and_splits_only_overlong_words() {
        assert_eq!(wrap("agent: the robot fell", 10), ["agent: the", "robot fell"]);
        assert_eq!(wrap("abcdefghijkl", 5), ["abcde", "fghij", "kl"]);
        assert_eq!(wrap("", 5), [""]);
        for line in wrap("recording stopped: No space left on device (os error 28)", 16) {
            assert!(columns(&line) <= 16, "{line}");
        }
    }

    #[test]
    fn segments_are_dropped_whole_in_their_order() {
        let segments = vec![
            Segment::new(0, vec![Span::raw("ARMED")]),
            Segment::new(2, vec![Span::raw("RTT 3 ms")]),
            Segment::new(0, vec![Span::raw("LINK OK")]),
            Segment::new(1, vec![Span::raw("loss 0.2%")]),
        ];
        assert_eq!(
            fit_segments(segments.clone(), " ", 80).to_string(),
            "ARMED RTT 3 ms LINK OK loss 0.2%"
        );
        assert_eq!(
            fit_segments(segments.clone(), " ", 24).to_string(),
            "ARMED LINK OK loss 0.2%"
        );
        assert_eq!(
            fit_segments(segments.clone(), " ", 13).to_string(),
            "ARMED LINK OK"
        );
        assert_eq!(fit_segments(segments, " ", 8).to_string(), "ARMED L…");
    }
}
