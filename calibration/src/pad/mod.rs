//! Gamepad calibration per controller UUID: centre, range, deadband, expo and reverse per axis.
