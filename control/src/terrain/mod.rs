//! Deciding the terrain from per-phase classifications with voting, hysteresis and a dwell time.
