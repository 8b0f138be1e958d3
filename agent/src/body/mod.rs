//! The Body trait and its implementations: LoLA socket and simulator.
