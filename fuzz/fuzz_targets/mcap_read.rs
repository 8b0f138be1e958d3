//! Fuzz target: reading damaged MCAP files with the logs crate: `info`, `check`, `LogIndex::open` with a
//! full replay, and `recover`. The logs readers take paths, so each input is written to a scratch file
//! first (one per fuzzing process). None of them may panic, and a recovered file must itself be readable.

#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

struct Scratch {
    input: PathBuf,
    recovered: PathBuf,
}

fn scratch() -> &'static Scratch {
    static SCRATCH: OnceLock<Scratch> = OnceLock::new();
    SCRATCH.get_or_init(|| {
        let directory = std::env::temp_dir().join(format!("nao-fuzz-mcap-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&directory);
        Scratch {
            input: directory.join("input.mcap"),
            recovered: directory.join("recovered.mcap"),
        }
    })
}

fuzz_target!(|data: &[u8]| {
    let scratch = scratch();
    if std::fs::write(&scratch.input, data).is_err() {
        return;
    }
    let _ = logs::info(&scratch.input);
    let _ = logs::check(&scratch.input);
    let _ = logs::is_finished(&scratch.input);
    if let Ok(mut index) = logs::LogIndex::open(&scratch.input) {
        for message in index.replay().take(10_000) {
            let _ = message;
        }
    }
    let _ = std::fs::remove_file(&scratch.recovered);
    if logs::recover(&scratch.input, &scratch.recovered).is_ok() {
        if let Err(error) = logs::info(&scratch.recovered) {
            panic!("a recovered file cannot be read: {error}");
        }
    }
});
