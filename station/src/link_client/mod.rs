//! The station's side of the QUIC link: latest sensor frame and link statistics, never blocking.
