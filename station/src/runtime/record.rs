//! Recording a live session: the one session recorder ([`session::record::SessionRecorder`]) on the
//! wall clock, which never blocks the control loop (a full queue drops and counts) and stamps with the
//! station's monotonic clock anchored to Unix time.

use logs::SessionInfo;

pub use session::record::SessionRecorder;

/// The recorder of live sessions: [`SessionRecorder::start_with`] makes one on the wall clock.
pub type LiveRecorder = SessionRecorder;

/// The metadata of a live session: the robot's name (which names the files), and on the loopback
/// simulator its seed and disturbances, because they change what the operator and the policies face.
pub fn live_session(robot: &str, loopback: Option<(u64, &sim::DisturbanceConfig)>) -> SessionInfo {
    let mut session = SessionInfo::new("live", robot);
    if let Some((seed, disturbances)) = loopback {
        session = session.with_seed(seed);
        crate::commands::disturbances::DisturbanceRecord::note_in(disturbances, &mut session);
    }
    session
}
