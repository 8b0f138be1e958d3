#!/usr/bin/env bash
# Fuzzing in CI: install cargo-fuzz if missing, replay every seed corpus, then run each target briefly.
# Bounded: FUZZ_SECONDS per target (default 20) over six targets, under 3 minutes of fuzzing in total
# (plus the first build of the sanitised targets). Runs on the stable toolchain: RUSTC_BOOTSTRAP=1 lets it
# accept the -Z sanitizer flags cargo-fuzz passes. A crash fails the script and leaves its input in
# fuzz/artifacts/<target>/; turn it into a test in tests/tests/fuzz_regressions.rs (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/../fuzz"

seconds="${FUZZ_SECONDS:-20}"
targets=(lola_sensor lola_actuator wire_decode wire_stream calibration_file mcap_read)
# Targets with a known, reported, not yet fixed crash (regression test ignored in
# tests/tests/fuzz_regressions.rs). Their corpus replay must pass; their fuzzing run is reported but does
# not fail the script unless FUZZ_STRICT=1. Remove a target from here once its bug is fixed. None today:
# mcap_read's out-of-memory of 2026-12-20 (a footer of the wrong length let a schema name claiming 2.5 GB
# past the reader's length guard) is fixed and kept as fuzz/regressions/mcap_read/footer_length_schema_name.
known_crashing=()
export RUSTC_BOOTSTRAP=1
known_failures=()

if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz.sh: installing cargo-fuzz" >&2
  cargo install cargo-fuzz --locked
fi

cargo fuzz build -O

for target in "${targets[@]}"; do
  mkdir -p "work/$target" "corpus/$target"
  echo "==> fuzz: replay corpus/$target"
  # -runs=0 executes every corpus input once and stops.
  cargo fuzz run -O "$target" "corpus/$target" -- -runs=0
  echo "==> fuzz: $target for ${seconds} s"
  # New inputs go to work/ (git-ignored), the first corpus directory; the seeds stay as committed.
  if cargo fuzz run -O "$target" "work/$target" "corpus/$target" -- \
    -max_total_time="$seconds" -max_len=8192 -timeout=10 -print_final_stats=1; then
    continue
  fi
  if [[ " ${known_crashing[*]} " == *" $target "* && "${FUZZ_STRICT:-0}" != 1 ]]; then
    echo "fuzz.sh: WARNING: $target crashed (known, reported bug; see docs/reliability.md)" >&2
    known_failures+=("$target")
  else
    echo "fuzz.sh: $target crashed; the input is in fuzz/artifacts/$target/" >&2
    exit 1
  fi
done
if [ ${#known_failures[@]} -gt 0 ]; then
  echo "fuzz.sh: clean apart from known crashes in: ${known_failures[*]}"
else
  echo "fuzz.sh: all targets ran clean"
fi
