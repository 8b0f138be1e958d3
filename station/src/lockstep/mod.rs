//! Lockstep sessions: simulator, agent executor and the station core in one loop on a virtual clock.
