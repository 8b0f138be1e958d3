//! The gamepad: a gilrs thread publishing the latest calibrated sample, behind the PadSource seam.
