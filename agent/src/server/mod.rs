//! The agent's QUIC server side: handshake, commands, datagrams.
