//! The watchdog: a pure state machine on the agent's clock that always ends in a stand or a sit.
