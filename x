#!/usr/bin/env bash
# The project's one entry point: `./x run` opens the station, `./x test` runs everything CI runs.
# Each command installs what is missing (Debian packages, Python test helpers) from the package registries.
set -euo pipefail
cd "$(dirname "$0")"

need_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

ensure_system_packages() {
  local missing=()
  pkg-config --exists libudev 2>/dev/null || missing+=(libudev-dev pkg-config)
  command -v tmux >/dev/null 2>&1 || missing+=(tmux)
  command -v cc >/dev/null 2>&1 || missing+=(build-essential)
  command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)
  if [ ${#missing[@]} -gt 0 ]; then
    echo "x: installing ${missing[*]}" >&2
    need_root apt-get update -qq
    DEBIAN_FRONTEND=noninteractive need_root apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
}

ensure_python_packages() {
  if ! python3 -c 'import mcap, jsonschema, msgpack, numpy, aioquic' 2>/dev/null; then
    echo "x: installing Python test helpers" >&2
    python3 -m pip install --quiet --disable-pip-version-check -r ci/requirements.txt
  fi
}

# Foxglove Studio's own JSON-schema parser, for tests/tests/foxglove_schemas.rs (docs/logs.md says why the
# whole @foxglove/studio-base package: no smaller package publishes it). Exactly the locked versions.
ensure_node_packages() {
  if [ ! -d tests/node/node_modules/@foxglove/studio-base ]; then
    echo "x: installing the Foxglove schema checker's npm packages" >&2
    npm ci --prefix tests/node --no-audit --no-fund --loglevel=error >/dev/null
  fi
}

step() { echo; echo "==> $*"; "$@"; }

case "${1:-help}" in
  run)
    shift
    ensure_system_packages
    cargo run --release --locked --bin station -- "$@"
    ;;
  agent)
    shift
    ensure_system_packages
    cargo run --release --locked --bin agent -- "$@"
    ;;
  test)
    ensure_system_packages
    ensure_python_packages
    ensure_node_packages
    start=$(date +%s)
    step cargo fmt --all --check
    step python3 ci/dependency_guard.py --self-test
    step python3 ci/dependency_guard.py --manifest-path Cargo.toml
    step cargo clippy --workspace --all-targets --locked -- -D warnings
    # Integration tests run the real binaries (agent, station, sim) from target/debug.
    step cargo build --workspace --bins --locked
    step cargo test --workspace --locked
    RUSTDOCFLAGS="-D warnings" step cargo doc --workspace --no-deps --locked
    # CI only proves the benchmarks build; the dev profile reuses the test build's (optimised) dependencies
    # instead of a second, release build of the whole workspace. Measure with plain `cargo bench`.
    step cargo bench --workspace --locked --no-run --profile dev
    # Replays every fuzz corpus and fuzzes each target briefly (installs cargo-fuzz on first use).
    FUZZ_SECONDS="${FUZZ_SECONDS:-15}" step bash ci/fuzz.sh
    echo; echo "x test: all steps passed in $(( $(date +%s) - start )) s"
    ;;
  *)
    echo "usage: ./x run [station args]   open the station (loopback simulator when no --robot)"
    echo "       ./x test                  everything CI runs"
    echo "       ./x agent [agent args]    run the robot-side agent"
    [ "${1:-help}" = help ] || exit 2
    ;;
esac
