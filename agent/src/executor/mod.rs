//! The per-cycle executor: walk program, corrections, limits and actuation.
