//! The deploy's progress: one line per robot, rewritten in place on a terminal (each robot's step and
//! time), or one line per change when the output is a file or a pipe (CI logs); then a summary.

use std::io::Write;
use std::time::Duration;

use super::{DeployFailure, Deployed, Progress, Rollback, Step};

/// The state of one robot's line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Line {
    /// Not started.
    Waiting,
    /// Running this step.
    Running(Step),
    /// Rolling back after a failure at this step.
    RollingBack(Step),
    /// Finished.
    Done(String),
}

/// The progress board.
#[derive(Debug)]
pub struct Board {
    names: Vec<String>,
    lines: Vec<Line>,
    width: usize,
    in_place: bool,
    drawn: bool,
}

impl Board {
    /// A board for these robots; `in_place` redraws the lines (a terminal).
    pub fn new(names: Vec<String>, in_place: bool) -> Self {
        let width = names.iter().map(String::len).max().unwrap_or(0).max(5);
        let lines = vec![Line::Waiting; names.len()];
        Board {
            names,
            lines,
            width,
            in_place,
            drawn: false,
        }
    }

    /// The text of robot `index`'s line; `elapsed` is the time since the deploy started.
    pub fn text(&self, index: usize, elapsed: Duration) -> String {
        let name = self.names.get(index).map(String::as_str).unwrap_or("?");
        let state = match self.lines.get(index) {
            Some(Line::Waiting) | None => "waiting".to_owned(),
            Some(Line::Running(step)) => format!(
                "[{}/{}] {:<8} at {:5.1} s",
                step.number(),
                Step::ALL.len(),
                step.name(),
                elapsed.as_secs_f64()
            ),
            Some(Line::RollingBack(step)) => format!("failed at {step}, rolling back…"),
            Some(Line::Done(text)) => text.clone(),
        };
        format!("{name:<width$}  {state}", width = self.width)
    }

    /// Record an event of robot `index` and show it.
    pub fn update(&mut self, index: usize, progress: &Progress, elapsed: &[Duration]) {
        if let Some(line) = self.lines.get_mut(index) {
            *line = match progress {
                Progress::Step(step) => Line::Running(*step),
                Progress::RollingBack(step) => Line::RollingBack(*step),
            };
        }
        self.show(index, elapsed);
    }

    /// Robot `index` finished with this result.
    pub fn finish(&mut self, index: usize, text: String, elapsed: &[Duration]) {
        if let Some(line) = self.lines.get_mut(index) {
            *line = Line::Done(text);
        }
        self.show(index, elapsed);
    }

    fn show(&mut self, index: usize, elapsed: &[Duration]) {
        let mut out = std::io::stdout().lock();
        let at = |i: usize| elapsed.get(i).copied().unwrap_or_default();
        if self.in_place {
            if self.drawn {
                let _ = write!(out, "\x1b[{}A", self.names.len());
            }
            for i in 0..self.names.len() {
                let _ = writeln!(out, "\x1b[2K{}", self.text(i, at(i)));
            }
            self.drawn = true;
        } else {
            let _ = writeln!(out, "{}", self.text(index, at(index)));
        }
        let _ = out.flush();
    }
}

/// One robot's final line.
pub fn result_text(result: &Result<Deployed, DeployFailure>, version: &str, elapsed: Duration) -> String {
    match result {
        Ok(deployed) => format!(
            "deployed {version} in {:.1} s: running (pid {}), fingerprint {}{}",
            elapsed.as_secs_f64(),
            deployed.pid,
            deployed.fingerprint.short(),
            if deployed.newly_paired {
                ", newly paired"
            } else {
                ""
            }
        ),
        Err(failure) => format!("FAILED {failure}"),
    }
}

/// The summary after all robots: counts, and each failure again with its robot and step.
pub fn summary(names: &[String], results: &[Result<Deployed, DeployFailure>], version: &str) -> String {
    let ok = results.iter().filter(|result| result.is_ok()).count();
    let mut text = format!("deployed {version} to {ok} of {} robots", results.len());
    for (name, result) in names.iter().zip(results) {
        if let Err(failure) = result {
            let state = match &failure.rollback {
                Rollback::NothingChanged => "previous agent untouched",
                Rollback::Restored { answers: true, .. } => "previous agent restored and answering",
                Rollback::Restored { answers: false, .. } => "previous agent restored, NOT answering",
                Rollback::Failed(_) => "ROLL-BACK FAILED",
            };
            text.push_str(&format!(
                "\n  {name}: failed at {}: {} ({state})",
                failure.step, failure.error
            ));
        }
    }
    text
}
