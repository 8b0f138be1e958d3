//! Reading, checking and recovering MCAP files, and statistics for log review.
