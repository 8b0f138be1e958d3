//! The station's `Hello`: what every station session, local or across the link, introduces itself with.

use protocol::{Hello, PROTOCOL_VERSION, schema_hash};

/// The station's `Hello`.
pub fn station_hello() -> Hello {
    Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: format!("station {}", env!("CARGO_PKG_VERSION")),
    }
}
