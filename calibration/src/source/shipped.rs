//! The calibration files shipped in `calibration/data`, compiled into every binary that links this crate.
//!
//! They are small (the TDSM model, the largest, is under 1 MB of JSON), so embedding them costs little and
//! means an installed binary needs no file beside it and no source tree. The user-config names are part
//! of the documented interface (docs/calibration.md): renaming one silently ignores users' overrides.

/// One shipped calibration: what it is called, where its override is looked for and its embedded bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shipped {
    /// What a person calls it, e.g. `gait database`; starts every start-up line and error.
    pub what: &'static str,
    /// The override's name inside the user's calibration directory, e.g. `gaits.json`.
    pub file_name: &'static str,
    /// The file in the repository the embedded copy was built from, e.g. `calibration/data/gaits.json`.
    pub source_file: &'static str,
    /// The embedded copy.
    pub bytes: &'static [u8],
}

/// The gait database (kind `gait_database`): one parameter set per terrain, ordinary and paper timing.
pub const GAIT_DATABASE: Shipped = Shipped {
    what: "gait database",
    file_name: "gaits.json",
    source_file: "calibration/data/gaits.json",
    bytes: include_bytes!("../../data/gaits.json"),
};

/// The recorded flat walk cycle (kind `walk_cycle`) that `trial` and `demonstrate` play back.
pub const WALK_CYCLE: Shipped = Shipped {
    what: "walk cycle",
    file_name: "walk_cycle.json",
    source_file: "calibration/data/walk_cycles/flat.json",
    bytes: include_bytes!("../../data/walk_cycles/flat.json"),
};

/// The terrain recognition model (kind `tdsm_model`) for the TDSM paper's timing (12.8 s period); the
/// gait database's `-paper` entries name it.
pub const TDSM_MODEL: Shipped = Shipped {
    what: "terrain model",
    file_name: "tdsm_model.json",
    source_file: "calibration/data/tdsm_model.json",
    bytes: include_bytes!("../../data/tdsm_model.json"),
};

/// The hand-tuned linear correction policy (kind `hand_tuned_policy`), the playback paper's baseline.
pub const HAND_TUNED_POLICY: Shipped = Shipped {
    what: "hand-tuned policy",
    file_name: "policy_hand_tuned.json",
    source_file: "calibration/data/policy_hand_tuned.json",
    bytes: include_bytes!("../../data/policy_hand_tuned.json"),
};

/// The correction policy learned from the scripted demonstrations (kind `learned_policy`).
pub const LEARNED_POLICY: Shipped = Shipped {
    what: "learned policy",
    file_name: "policy_learned.json",
    source_file: "calibration/data/policy_learned.json",
    bytes: include_bytes!("../../data/policy_learned.json"),
};

/// The terrain recognition model for the operator's 0.8 s walk (16 slots of 50 ms); the gait database's
/// ordinary entries name it.
pub const TDSM_MODEL_ORDINARY: Shipped = Shipped {
    what: "terrain model (ordinary timing)",
    file_name: "tdsm_model_ordinary.json",
    source_file: "calibration/data/tdsm_model_ordinary.json",
    bytes: include_bytes!("../../data/tdsm_model_ordinary.json"),
};

/// Every shipped terrain model; a gait database entry names one by its `file_name`.
pub const TDSM_MODELS: [Shipped; 2] = [TDSM_MODEL, TDSM_MODEL_ORDINARY];

/// The shipped terrain model of that file name.
pub fn tdsm_model_named(file_name: &str) -> Option<Shipped> {
    TDSM_MODELS
        .iter()
        .find(|shipped| shipped.file_name == file_name)
        .copied()
}

/// Every shipped calibration, in the order docs/calibration.md lists them.
pub const ALL: [Shipped; 6] = [
    GAIT_DATABASE,
    WALK_CYCLE,
    TDSM_MODEL,
    TDSM_MODEL_ORDINARY,
    HAND_TUNED_POLICY,
    LEARNED_POLICY,
];
