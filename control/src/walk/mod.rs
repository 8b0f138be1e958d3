//! Walk programs executed one body cycle at a time: stand, gait, playback and sit, with gait switches at cycle boundaries.
