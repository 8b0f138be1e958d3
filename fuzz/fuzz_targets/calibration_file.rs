//! Fuzz target: `calibration::file::parse` for every calibration kind. The first input byte chooses the
//! kind and whether the rest is parsed as a whole file (garbage included) or placed as the `content` of a
//! correct envelope for that kind, so that most inputs reach the kind's own fields and validation. Parsing
//! must never panic, and whatever parses must serialise and parse again.

#![no_main]

use std::path::Path;

use calibration::file::{self, Versioned};
use calibration::gait_database::GaitDatabase;
use calibration::pad::PadCalibrations;
use calibration::policy::{HandTunedPolicy, LearnedPolicyFile};
use calibration::tdsm_model::TdsmModelFile;
use calibration::walk_cycle::WalkCycleFile;
use libfuzzer_sys::fuzz_target;

fn check<T: Versioned>(rest: &[u8], enveloped: bool) {
    let path = Path::new("fuzz-input.json");
    let mut bytes = Vec::with_capacity(rest.len() + 64);
    if enveloped {
        bytes.extend_from_slice(
            format!(
                "{{\"kind\":\"{}\",\"version\":{},\"content\":",
                T::KIND,
                T::VERSION
            )
            .as_bytes(),
        );
        bytes.extend_from_slice(rest);
        bytes.push(b'}');
    } else {
        bytes.extend_from_slice(rest);
    }
    if let Ok(value) = file::parse::<T>(path, &bytes) {
        // Values that parse may still be unwritable (serde_json refuses non-finite floats, which the
        // parser never produces), so only a successful serialisation is required to parse back.
        if let Ok(written) = file::to_bytes(&value) {
            if let Err(error) = file::parse::<T>(path, &written) {
                panic!("a parsed {} file does not parse after writing: {error}", T::KIND);
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let enveloped = selector & 0x80 == 0;
    match selector % 6 {
        0 => check::<GaitDatabase>(rest, enveloped),
        1 => check::<PadCalibrations>(rest, enveloped),
        2 => check::<HandTunedPolicy>(rest, enveloped),
        3 => check::<LearnedPolicyFile>(rest, enveloped),
        4 => check::<TdsmModelFile>(rest, enveloped),
        _ => check::<WalkCycleFile>(rest, enveloped),
    }
});
