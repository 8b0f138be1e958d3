//! Real-time scheduling for the body thread. The agent owns an 83 Hz loop that must answer LoLA within
//! its 12 ms cycle; under the default time-sharing policy any busy process on the robot (or on a shared
//! test machine) can make it miss cycles. With SCHED_FIFO the body thread runs as soon as it is runnable.
//! Asking needs a privilege (root, CAP_SYS_NICE or an rtprio limit); without it the agent says so and runs
//! with normal scheduling.

use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
    set_thread_priority_and_policy, thread_native_id,
};

/// SCHED_FIFO priority of the body thread: above ordinary real-time helpers, well below the kernel's own
/// (99), so the loop can never starve interrupt threads on the robot.
pub const BODY_THREAD_PRIORITY: u8 = 40;

/// SCHED_FIFO priority of the network threads, below the body thread. They briefly lock the executor the
/// body thread needs every cycle; at normal priority one preempted while holding that lock made the body
/// thread wait behind other processes (priority inversion: 19.8 ms once in 10 minutes).
pub const NETWORK_THREAD_PRIORITY: u8 = 30;

/// How the body thread is scheduled.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BodyScheduling {
    /// SCHED_FIFO at this priority.
    RealTime {
        /// The SCHED_FIFO priority.
        priority: u8,
    },
    /// Normal time sharing, and why real-time was refused.
    Normal {
        /// What the system said.
        reason: String,
    },
}

impl std::fmt::Display for BodyScheduling {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BodyScheduling::RealTime { priority } => write!(formatter, "SCHED_FIFO priority {priority}"),
            BodyScheduling::Normal { reason } => {
                write!(formatter, "normal scheduling (SCHED_FIFO refused: {reason})")
            }
        }
    }
}

/// Ask for SCHED_FIFO at [`BODY_THREAD_PRIORITY`] for the calling thread.
pub fn promote_current_thread() -> BodyScheduling {
    promote_current_thread_to(BODY_THREAD_PRIORITY)
}

/// Ask for SCHED_FIFO at `fifo_priority` (1..=99) for the calling thread.
pub fn promote_current_thread_to(fifo_priority: u8) -> BodyScheduling {
    let priority = match ThreadPriorityValue::try_from(fifo_priority) {
        Ok(value) => ThreadPriority::Crossplatform(value),
        Err(reason) => {
            return BodyScheduling::Normal {
                reason: reason.to_string(),
            };
        }
    };
    let policy = ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo);
    match set_thread_priority_and_policy(thread_native_id(), priority, policy) {
        Ok(()) => BodyScheduling::RealTime {
            priority: fifo_priority,
        },
        Err(error) => BodyScheduling::Normal {
            reason: format!("{error:?}"),
        },
    }
}
