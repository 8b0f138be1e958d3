//! Versioned TDSM model files: feature spec, normalisation, per-phase weights, data hash and metrics.
