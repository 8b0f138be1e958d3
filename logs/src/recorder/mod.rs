//! The MCAP recorder thread behind a bounded queue, with the flush and fsync policy.
