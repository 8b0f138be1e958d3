//! The station's decision core: one pure step from inputs to commands, used live, in lockstep and in replay.
