//! A scripted human demonstrator that watches torso tilt with a reaction delay and tilts a virtual pad.
