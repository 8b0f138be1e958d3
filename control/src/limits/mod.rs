//! Safety limits every actuation passes through: NaN rejection, rate limiting and joint-limit clamping.
