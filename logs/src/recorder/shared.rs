//! State shared between the callers of the recorder and its thread: counters, the buffer pool, the stop
//! flags and the final outcome. Everything here is lock-free except the rare paths (alert, outcome, pool).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Duration;

use super::types::{FinishReport, MessageTime, RecorderAlert, RecorderStats};
use crate::topic::TopicInfo;

/// One unit of work for the recorder thread.
pub(crate) enum Entry {
    Message {
        topic: Arc<TopicInfo>,
        time: MessageTime,
        data: Vec<u8>,
    },
    Metadata {
        name: String,
        values: BTreeMap<String, String>,
    },
    Attachment {
        name: String,
        media_type: String,
        log_time: u64,
        data: Vec<u8>,
    },
    KeyEvent,
    Finish,
}

#[derive(Default)]
pub(crate) struct Counters {
    pub(crate) queued: AtomicU64,
    pub(crate) written: AtomicU64,
    pub(crate) dropped_queue_full: AtomicU64,
    pub(crate) dropped_stopped: AtomicU64,
    pub(crate) rejected: AtomicU64,
    pub(crate) flushes: AtomicU64,
    pub(crate) syncs: AtomicU64,
}

impl Counters {
    pub(crate) fn add(counter: &AtomicU64) {
        counter.fetch_add(1, Ordering::Relaxed);
    }

    pub(crate) fn snapshot(&self) -> RecorderStats {
        let read = |counter: &AtomicU64| counter.load(Ordering::Relaxed);
        RecorderStats {
            queued: read(&self.queued),
            written: read(&self.written),
            dropped_queue_full: read(&self.dropped_queue_full),
            dropped_stopped: read(&self.dropped_stopped),
            rejected: read(&self.rejected),
            flushes: read(&self.flushes),
            syncs: read(&self.syncs),
        }
    }
}

#[derive(Default)]
struct Outcome {
    alert: Option<RecorderAlert>,
    result: Option<Result<FinishReport, RecorderAlert>>,
}

/// Shared between the handle(s) and the thread.
#[derive(Default)]
pub(crate) struct Shared {
    pub(crate) counters: Counters,
    /// Set when a finish could not be queued (queue full): the thread checks it every message.
    pub(crate) finish_requested: AtomicBool,
    /// Set by the thread when it has stopped (finished or failed), before its receiver goes away.
    pub(crate) stopped: AtomicBool,
    /// Set when a key event could not be queued.
    pub(crate) sync_requested: AtomicBool,
    outcome: Mutex<Outcome>,
    done: Condvar,
    pool: Mutex<Vec<Vec<u8>>>,
    pool_limit: usize,
    /// The part being written, once the session has rotated.
    current_part: Mutex<Option<PathBuf>>,
}

/// Buffers bigger than this are not kept, so one huge message does not pin its memory forever.
const LARGEST_POOLED_BUFFER: usize = 64 * 1024;

impl Shared {
    pub(crate) fn new(pool_limit: usize) -> Self {
        Shared {
            pool_limit,
            ..Shared::default()
        }
    }

    fn lock_outcome(&self) -> MutexGuard<'_, Outcome> {
        // A poisoned lock only means a thread panicked while holding it; the values are still whole.
        self.outcome
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// An empty buffer, reused when possible so the hot path does not allocate.
    pub(crate) fn take_buffer(&self) -> Vec<u8> {
        match self.pool.try_lock() {
            Ok(mut pool) => pool.pop().unwrap_or_default(),
            Err(_) => Vec::new(),
        }
    }

    pub(crate) fn return_buffer(&self, mut buffer: Vec<u8>) {
        if buffer.capacity() > LARGEST_POOLED_BUFFER {
            return;
        }
        buffer.clear();
        if let Ok(mut pool) = self.pool.try_lock()
            && pool.len() < self.pool_limit
        {
            pool.push(buffer);
        }
    }

    pub(crate) fn set_current_part(&self, path: PathBuf) {
        *self
            .current_part
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner()) = Some(path);
    }

    /// The part being written, `None` before the first rotation.
    pub(crate) fn current_part(&self) -> Option<PathBuf> {
        self.current_part
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .clone()
    }

    pub(crate) fn raise_alert(&self, alert: RecorderAlert) {
        let mut outcome = self.lock_outcome();
        if outcome.alert.is_none() {
            outcome.alert = Some(alert);
        }
    }

    /// Whether new messages can no longer be written.
    pub(crate) fn is_closing(&self) -> bool {
        self.finish_requested.load(Ordering::Relaxed) || self.stopped.load(Ordering::Acquire)
    }

    pub(crate) fn alert(&self) -> Option<RecorderAlert> {
        self.lock_outcome().alert.clone()
    }

    pub(crate) fn set_result(&self, result: Result<FinishReport, RecorderAlert>) {
        self.stopped.store(true, Ordering::Release);
        self.lock_outcome().result = Some(result);
        self.done.notify_all();
    }

    pub(crate) fn result(&self) -> Option<Result<FinishReport, RecorderAlert>> {
        self.lock_outcome().result.clone()
    }

    /// Wait until the thread has set its result, at most `timeout`.
    pub(crate) fn wait_result(&self, timeout: Duration) -> Option<Result<FinishReport, RecorderAlert>> {
        let guard = self.lock_outcome();
        let (guard, _) = self
            .done
            .wait_timeout_while(guard, timeout, |outcome| outcome.result.is_none())
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        guard.result.clone()
    }
}
