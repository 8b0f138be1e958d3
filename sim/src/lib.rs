//! The loopback simulator: a rigid-body NAO (rapier3d) on configurable terrain.
//!
//! It synthesises LoLA-level sensors (IMU, FSR, joints) with a seeded noise model, applies disturbances and
//! detects falls, and can serve a LoLA-compatible socket so the real agent runs against it unchanged. It is
//! *not* a controller: it only executes the joint targets it is given, and its ground truth is kept apart
//! from the sensors so that no controller can read it by accident.
