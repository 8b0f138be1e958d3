//! Real-time scheduling for the body thread. The agent owns an 83 Hz loop that must answer LoLA within
//! its 12 ms cycle; under the default time-sharing policy any busy process on the robot (or on a shared
//! test machine) can make it miss cycles. With SCHED_FIFO the body thread runs as soon as it is runnable.
//! Asking needs a privilege (root, CAP_SYS_NICE or an rtprio limit); without it the agent says so and runs
//! with normal scheduling.
//!
//! The agent also locks all its memory ([`lock_memory`]): a page of the loop's code or data swapped out, or
//! first touched, costs a page fault of milliseconds at the moment it is needed. Locking needs a memlock
//! limit (the systemd unit's `LimitMEMLOCK=infinity`) or CAP_IPC_LOCK; without it the agent says so and
//! runs unlocked.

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

/// Whether the agent's memory is locked in RAM.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MemoryLock {
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` succeeded: every page, present and future, stays in RAM.
    Locked,
    /// The lock was refused, and why.
    Unlocked {
        /// What the system said.
        reason: String,
    },
}

impl std::fmt::Display for MemoryLock {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MemoryLock::Locked => write!(formatter, "memory locked (current and future pages)"),
            MemoryLock::Unlocked { reason } => write!(
                formatter,
                "memory not locked ({reason}; give the agent LimitMEMLOCK=infinity or CAP_IPC_LOCK), \
                 running on"
            ),
        }
    }
}

/// Lock every current and future page of the process in RAM (`mlockall(MCL_CURRENT | MCL_FUTURE)`).
/// Call it once at start, before the threads exist, so their stacks are locked as they are made.
///
/// Only with an unlimited memlock limit or as root: under a finite limit `MCL_FUTURE` would make every
/// allocation past the limit fail later, in the middle of the loop, which is worse than not locking.
pub fn lock_memory() -> MemoryLock {
    use nix::sys::mman::{MlockAllFlags, mlockall};
    use nix::sys::resource::{RLIM_INFINITY, Resource, getrlimit};
    let unlimited = getrlimit(Resource::RLIMIT_MEMLOCK).is_ok_and(|(soft, _)| soft == RLIM_INFINITY);
    if !unlimited && !nix::unistd::geteuid().is_root() {
        let limit = match getrlimit(Resource::RLIMIT_MEMLOCK) {
            Ok((soft, _)) => format!("{} KiB", soft / 1024),
            Err(errno) => format!("unknown ({})", errno.desc()),
        };
        return MemoryLock::Unlocked {
            reason: format!(
                "the memlock limit is {limit}, not unlimited, and locking future pages under a limit would \
                 make later allocations fail"
            ),
        };
    }
    match mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE) {
        Ok(()) => MemoryLock::Locked,
        Err(errno) => MemoryLock::Unlocked {
            reason: match errno {
                nix::errno::Errno::EPERM => "mlockall: not permitted".to_owned(),
                nix::errno::Errno::ENOMEM => "mlockall: the memlock limit is too low".to_owned(),
                other => format!("mlockall: {}", other.desc()),
            },
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_lock_says_how_to_allow_it() {
        let refused = MemoryLock::Unlocked {
            reason: "mlockall: not permitted".to_owned(),
        };
        let text = refused.to_string();
        assert!(
            text.contains("not permitted") && text.contains("LimitMEMLOCK=infinity"),
            "{text}"
        );
        assert_eq!(
            MemoryLock::Locked.to_string(),
            "memory locked (current and future pages)"
        );
    }
}
