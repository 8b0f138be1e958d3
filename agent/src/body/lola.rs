//! LoLA body: placeholder until written.
