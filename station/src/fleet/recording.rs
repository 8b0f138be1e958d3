//! Recording the robots the fleet board only monitors: one MCAP file per robot, named after it, with
//! every frame the link receives (sensors, the robot in 3-D for Foxglove), the robot's events and the
//! link's health once a second. No station core steps on a monitored robot, so these files have no core
//! inputs or outputs: they are for review and Foxglove, not for replay.
//!
//! Each recording runs on its own thread, which polls the link's latest frame every 2 ms (frames come
//! every 12 ms) so that the board's 10 Hz loop never decides what is recorded. While the robot is
//! operated in the usual view, that view records it (its own file, with the core's inputs and outputs)
//! and this recording pauses, so no frame is written twice.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use link::BlockingStationLink;
use logs::SessionInfo;
use protocol::AgentEvent;

use crate::runtime::record::LiveRecorder;
use crate::setup::{GaitTiming, WalkChoice, station_config_at};

/// How often the recording thread looks for a new frame.
const POLL: Duration = Duration::from_millis(2);
/// How often the link's health is recorded.
const LINK_EVERY: Duration = Duration::from_secs(1);

/// One monitored robot's recording.
#[derive(Debug)]
pub struct MonitorRecording {
    file: PathBuf,
    paused: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Result<PathBuf, String>>>,
}

impl MonitorRecording {
    /// Start recording robot `name` from `link`, into `directory` (or the default log directory), in a
    /// file named after the date, the time and the robot.
    pub fn start(
        name: &str,
        link: Arc<BlockingStationLink>,
        directory: Option<&Path>,
    ) -> Result<Self, String> {
        let session = SessionInfo::new("monitor", name);
        let path = match directory {
            Some(directory) => {
                let file = logs::session_file_name(&session, std::time::SystemTime::now());
                logs::unused_path(directory, &file)
            }
            None => logs::default_log_path(&session, std::time::SystemTime::now())
                .map_err(|error| format!("robot {name}: no log file: {error}"))?,
        };
        let config = station_config_at(&WalkChoice::Gait, GaitTiming::Ordinary)
            .map_err(|error| format!("robot {name}: {error}"))?;
        let mut recorder = LiveRecorder::start_with(Some(&path), session, &config)
            .map_err(|error| format!("robot {name}: recording could not start: {error}"))?;
        let paused = Arc::new(AtomicBool::new(false));
        let stop = Arc::new(AtomicBool::new(false));
        let (thread_paused, thread_stop) = (Arc::clone(&paused), Arc::clone(&stop));
        let mut events = link.inner().map(link::StationLink::subscribe_events);
        let thread = std::thread::Builder::new()
            .name(format!("fleet-record-{name}"))
            .spawn(move || {
                let mut last_sequence = None;
                let mut last_link = Instant::now();
                let mut pending: Vec<AgentEvent> = Vec::new();
                while !thread_stop.load(Ordering::Relaxed) {
                    std::thread::sleep(POLL);
                    if let Some(receiver) = &mut events {
                        while let Ok(event) = receiver.try_recv() {
                            pending.push(event);
                        }
                    }
                    if thread_paused.load(Ordering::Relaxed) {
                        pending.clear();
                        continue;
                    }
                    if let Some(frame) = link.latest_frame()
                        && last_sequence != Some(frame.sequence)
                    {
                        last_sequence = Some(frame.sequence);
                        recorder.record_monitored(&frame, &pending);
                        pending.clear();
                    }
                    if last_link.elapsed() >= LINK_EVERY {
                        last_link = Instant::now();
                        recorder.record_link(&link.statistics());
                    }
                }
                recorder.finish().map_err(|error| error.to_string())
            })
            .map_err(|error| format!("robot {name}: no recording thread: {error}"))?;
        Ok(MonitorRecording {
            file: path,
            paused,
            stop,
            thread: Some(thread),
        })
    }

    /// The file it records to.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Pause (while the robot is operated in the usual view, which records it) or resume.
    pub fn set_paused(&self, paused: bool) {
        self.paused.store(paused, Ordering::Relaxed);
    }

    /// Stop and finish the file; its path, or why it could not be finished.
    pub fn finish(mut self) -> Result<PathBuf, String> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(outcome)) => outcome,
            Some(Err(_)) => Err(format!(
                "the recording of {} stopped unexpectedly",
                self.file.display()
            )),
            None => Ok(self.file.clone()),
        }
    }
}

impl Drop for MonitorRecording {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}
