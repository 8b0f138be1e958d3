//! The gait database: one validated parameter set per terrain.
