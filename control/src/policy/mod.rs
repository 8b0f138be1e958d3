//! Correction policies: open-loop, hand-tuned linear, and learned per-bin from demonstrations.
