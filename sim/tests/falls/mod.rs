//! Shared fall-protection harness for the integration tests.
pub mod harness;
