//! Running-mean and running-median smoothers with a fixed window.
