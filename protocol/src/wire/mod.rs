//! The station↔agent wire encoding: compact, bounded, and never panicking on bad input.
