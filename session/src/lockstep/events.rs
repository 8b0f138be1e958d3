//! The events of a lockstep session, for `/events` (`foxglove.Log`): what a live session's events panel
//! would have shown, derived from each recorded cycle, since a lockstep session has no operator screen.
//! Operator actions, the station's gait switches and terrain decisions, the simulator's pushes and the
//! fall, the agent's watchdog transitions and every other agent event (also on `/agent/events`).

use control::station::OperatorEvent;
use logs::LogLevel;
use protocol::{AgentEvent, WatchdogState};

use crate::record::RecordedCycle;

/// One line for `/events`: severity, who says so, and the text.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionEvent {
    /// Severity, as Foxglove's Log panel colours it.
    pub level: LogLevel,
    /// `operator`, `station`, `simulator` or `agent`.
    pub name: &'static str,
    /// What happened, for a person.
    pub text: String,
}

/// Follows a session's cycles and tells what changed; remembers what it has told.
#[derive(Debug, Default)]
pub struct SessionEvents {
    watchdog: Option<WatchdogState>,
    last_push: u32,
    fallen: bool,
}

impl SessionEvents {
    /// The events of `cycle`, in the order they happened within it.
    pub fn of(&mut self, cycle: &RecordedCycle<'_>) -> Vec<SessionEvent> {
        let mut events: Vec<SessionEvent> = cycle.events.iter().map(operator_event).collect();
        let telemetry = &cycle.output.telemetry;
        if let Some((gait, cause)) = telemetry.gait_switch {
            events.push(event(
                LogLevel::Info,
                "station",
                format!("gait switched to {} ({cause})", gait_words(gait)),
            ));
        }
        if let Some(estimate) = telemetry.terrain.filter(|estimate| estimate.switched) {
            events.push(event(
                LogLevel::Info,
                "station",
                format!(
                    "terrain recognised as {} (period {}, phase {}, probability {:.2})",
                    estimate.decision, estimate.cycle, estimate.phase, estimate.confidence
                ),
            ));
        }
        if let Some(truth) = cycle.truth {
            if let Some(push) = truth.last_push.filter(|push| push.number > self.last_push) {
                self.last_push = push.number;
                events.push(event(
                    LogLevel::Warning,
                    "simulator",
                    format!(
                        "push {}: {:.2} N·s from {:.0}°",
                        push.number,
                        push.impulse,
                        push.direction.to_degrees()
                    ),
                ));
            }
            if truth.fallen && !self.fallen {
                self.fallen = true;
                events.push(event(LogLevel::Error, "simulator", "the robot fell".to_owned()));
            }
        }
        if let Some(frame) = cycle.frame {
            let watchdog = frame.agent.watchdog;
            if self.watchdog.is_some_and(|before| before != watchdog) {
                events.push(event(
                    watchdog_level(watchdog),
                    "agent",
                    format!("watchdog {}", watchdog_words(watchdog)),
                ));
            }
            self.watchdog = Some(watchdog);
        }
        for agent_event in cycle.agent_events {
            // Watchdog transitions are told from the frames above, once.
            if !matches!(agent_event, AgentEvent::Watchdog(_)) {
                events.push(agent(agent_event));
            }
        }
        events
    }
}

fn event(level: LogLevel, name: &'static str, text: String) -> SessionEvent {
    SessionEvent { level, name, text }
}

fn operator_event(operator: &OperatorEvent) -> SessionEvent {
    let text = operator.to_string();
    let level = match operator {
        OperatorEvent::EmergencyStop => LogLevel::Error,
        OperatorEvent::ForceRelax => LogLevel::Warning,
        _ => LogLevel::Info,
    };
    event(level, "operator", text)
}

fn gait_words(gait: protocol::GaitTag) -> &'static str {
    match gait {
        protocol::GaitTag::None => "no",
        protocol::GaitTag::Flat => "flat",
        protocol::GaitTag::Uphill => "uphill",
        protocol::GaitTag::Downhill => "downhill",
        protocol::GaitTag::Custom => "custom",
    }
}

fn watchdog_level(state: WatchdogState) -> LogLevel {
    match state {
        WatchdogState::Nominal => LogLevel::Info,
        _ => LogLevel::Warning,
    }
}

fn watchdog_words(state: WatchdogState) -> &'static str {
    match state {
        WatchdogState::Nominal => "nominal again",
        WatchdogState::HoldingStand => "holding a stand (no setpoints from the station)",
        WatchdogState::SittingDown => "sitting down (no heartbeats from the station)",
        WatchdogState::Seated => "seated and relaxed; re-arm to continue",
    }
}

fn agent(agent_event: &AgentEvent) -> SessionEvent {
    let (level, text) = match agent_event {
        AgentEvent::Fall { direction } => (LogLevel::Error, format!("fall detected ({direction})")),
        AgentEvent::Watchdog(state) => (
            watchdog_level(*state),
            format!("watchdog {}", watchdog_words(*state)),
        ),
        AgentEvent::LimitClamps { count } => (
            LogLevel::Info,
            format!("{count} joint targets clamped to the limits"),
        ),
        AgentEvent::LolaFault(fault) => (LogLevel::Error, format!("LoLA fault: {fault}")),
        AgentEvent::GaitSwitched(gait) => (
            LogLevel::Info,
            format!("now walking the {} gait", gait_words(*gait)),
        ),
        AgentEvent::CorrectionRejected(reason) => {
            (LogLevel::Warning, format!("correction rejected: {reason}"))
        }
        AgentEvent::Heat { joint, level } => {
            (LogLevel::Warning, format!("{} is {}", joint.name(), level.word()))
        }
        AgentEvent::Battery { level, charge } => (
            LogLevel::Warning,
            format!("battery {} at {:.0} %", level.word(), charge * 100.0),
        ),
        AgentEvent::Control(notice) => (LogLevel::Warning, notice.to_string()),
        AgentEvent::GetUp(getup) => (LogLevel::Warning, getup.to_string()),
    };
    event(level, "agent", text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use control::station::{StepOutput, SwitchCause};
    use protocol::{GaitTag, SensorFrame};

    fn cycle<'a>(
        events: &'a [OperatorEvent],
        output: &'a StepOutput,
        frame: &'a SensorFrame,
        agent_events: &'a [AgentEvent],
    ) -> RecordedCycle<'a> {
        RecordedCycle {
            time: std::time::Duration::ZERO,
            frame: Some(frame),
            events,
            demonstration: None,
            output,
            truth: None,
            outcomes: &[],
            agent_events,
        }
    }

    #[test]
    fn operator_actions_gait_switches_watchdog_transitions_and_agent_events_are_told_once() {
        let mut told = SessionEvents::default();
        let quiet = StepOutput::default();
        let mut frame = SensorFrame::default();
        let first = told.of(&cycle(&[OperatorEvent::Arm], &quiet, &frame, &[]));
        assert_eq!(first.len(), 1);
        assert_eq!((first[0].name, first[0].text.as_str()), ("operator", "arm"));

        let mut switching = StepOutput::default();
        switching.telemetry.gait_switch = Some((GaitTag::Uphill, SwitchCause::Operator));
        frame.agent.watchdog = WatchdogState::HoldingStand;
        let agent_events = [
            AgentEvent::Fall {
                direction: protocol::FallDirection::Front,
            },
            AgentEvent::Watchdog(WatchdogState::HoldingStand),
        ];
        let lines: Vec<String> = told
            .of(&cycle(&[], &switching, &frame, &agent_events))
            .iter()
            .map(|event| format!("{}: {}", event.name, event.text))
            .collect();
        assert_eq!(
            lines,
            [
                "station: gait switched to uphill (the operator forced it)",
                "agent: watchdog holding a stand (no setpoints from the station)",
                "agent: fall detected (forward)",
            ]
        );
        // Nothing changed: nothing to tell.
        assert!(told.of(&cycle(&[], &quiet, &frame, &[])).is_empty());
    }
}
