//! Parsing recorded evdev samples in `evtest` text format, the form the fixtures are kept in.
//!
//! `evtest` prints a header (`Input device name: "…"`, the axis list) and then one line per event:
//! `Event: time 1700000000.123456, type 3 (EV_ABS), code 1 (ABS_Y), value 8190` and, after each
//! complete reading, `Event: time …, -------------- SYN_REPORT ------------`. Other lines are ignored.

use std::time::Duration;

/// One event of a motion device.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionEvent {
    /// An absolute axis changed.
    Absolute {
        /// Kernel timestamp.
        time: Duration,
        /// `EV_ABS` code.
        code: u16,
        /// Raw value.
        value: i32,
    },
    /// The end of one complete reading (`SYN_REPORT`).
    Report {
        /// Kernel timestamp.
        time: Duration,
    },
}

/// A parsed recording.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct EvtestRecording {
    /// The device name from the header, if present.
    pub name: Option<String>,
    /// The events in order.
    pub events: Vec<MotionEvent>,
}

/// A line that looks like an event but cannot be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("evtest line {line}: {problem}: {text:?}")]
pub struct EvtestError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub problem: &'static str,
    /// The line.
    pub text: String,
}

const EV_SYN: u16 = 0;
const EV_ABS: u16 = 3;

fn parse_time(text: &str) -> Option<Duration> {
    let (seconds, micros) = text.trim().split_once('.')?;
    let seconds: u64 = seconds.parse().ok()?;
    let micros: u32 = micros.parse().ok()?;
    (micros < 1_000_000).then(|| Duration::new(seconds, micros * 1000))
}

/// The number before the first space of a field such as `3 (EV_ABS)`.
fn leading_number<T: std::str::FromStr>(field: &str) -> Option<T> {
    field.split_whitespace().next()?.parse().ok()
}

/// Parse an `evtest` recording. Unknown lines are skipped; a malformed event line is an error naming it.
pub fn parse_evtest(text: &str) -> Result<EvtestRecording, EvtestError> {
    let mut recording = EvtestRecording::default();
    for (index, line) in text.lines().enumerate() {
        let error = |problem| EvtestError {
            line: index + 1,
            problem,
            text: line.to_owned(),
        };
        if let Some(name) = line.strip_prefix("Input device name:") {
            recording.name = Some(name.trim().trim_matches('"').to_owned());
            continue;
        }
        let Some(rest) = line.strip_prefix("Event: time ") else {
            continue;
        };
        let (time, rest) = rest
            .split_once(',')
            .ok_or_else(|| error("no comma after the time"))?;
        let time = parse_time(time).ok_or_else(|| error("bad time"))?;
        let rest = rest.trim();
        if rest.contains("SYN_REPORT") {
            recording.events.push(MotionEvent::Report { time });
            continue;
        }
        let mut fields = rest.split(", ");
        let kind = fields.next().and_then(|f| f.strip_prefix("type "));
        let code = fields.next().and_then(|f| f.strip_prefix("code "));
        let value = fields.next().and_then(|f| f.strip_prefix("value "));
        let (Some(kind), Some(code), Some(value)) = (kind, code, value) else {
            return Err(error("expected `type …, code …, value …`"));
        };
        let kind: u16 = leading_number(kind).ok_or_else(|| error("bad type"))?;
        let code: u16 = leading_number(code).ok_or_else(|| error("bad code"))?;
        let value: i32 = value.trim().parse().map_err(|_| error("bad value"))?;
        match kind {
            EV_ABS => recording.events.push(MotionEvent::Absolute { time, code, value }),
            EV_SYN => recording.events.push(MotionEvent::Report { time }),
            // Keys, misc timestamps and the like carry no attitude.
            _ => {}
        }
    }
    Ok(recording)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_header_events_and_reports() {
        let text = "Input driver version is 1.0.1\n\
            Input device name: \"DualSense Wireless Controller Motion Sensors\"\n\
            Event: time 1700000000.010000, type 3 (EV_ABS), code 1 (ABS_Y), value 8190\n\
            Event: time 1700000000.010000, type 4 (EV_MSC), code 5 (MSC_TIMESTAMP), value 10\n\
            Event: time 1700000000.010000, -------------- SYN_REPORT ------------\n";
        let recording = parse_evtest(text).unwrap();
        assert_eq!(
            recording.name.as_deref(),
            Some("DualSense Wireless Controller Motion Sensors")
        );
        let time = Duration::new(1_700_000_000, 10_000_000);
        assert_eq!(
            recording.events,
            vec![
                MotionEvent::Absolute {
                    time,
                    code: 1,
                    value: 8190
                },
                MotionEvent::Report { time }
            ]
        );
    }

    #[test]
    fn a_broken_event_line_is_named() {
        let error = parse_evtest("x\nEvent: time 12.5, type 3 (EV_ABS), code 1 (ABS_Y)\n").unwrap_err();
        assert_eq!(error.line, 2);
        assert!(error.to_string().contains("line 2"));
        assert!(parse_evtest("Event: time 1.x, type 3, code 1, value 2").is_err());
    }
}
