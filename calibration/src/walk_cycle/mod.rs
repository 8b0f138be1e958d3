//! Recorded walk cycles stored as calibration files.
