//! Unit tests of the LoLA codec against hand-assembled bytes: every marker written out literally in test
//! code, so the codec's own writer is never its own reference.

mod actuator;
mod hand;
mod sensor;
