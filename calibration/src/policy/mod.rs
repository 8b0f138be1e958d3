//! Correction policy files: hand-tuned linear parameters and learned per-bin tables.
