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
  # The NAO build's checks: `file` (static?), objdump (no AVX), systemd-analyze (the unit).
  command -v file >/dev/null 2>&1 || missing+=(file)
  command -v objdump >/dev/null 2>&1 || missing+=(binutils)
  command -v systemd-analyze >/dev/null 2>&1 || missing+=(systemd)
  command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)
  # station deploy and station logs fetch run the system ssh/scp; their tests start Debian's sshd.
  { command -v /usr/sbin/sshd >/dev/null 2>&1 && command -v scp >/dev/null 2>&1; } || missing+=(openssh-server openssh-client)
  if [ ${#missing[@]} -gt 0 ]; then
    echo "x: installing ${missing[*]}" >&2
    need_root apt-get update -qq
    DEBIAN_FRONTEND=noninteractive need_root apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
}

ensure_python_packages() {
  if ! python3 -c 'import mcap, jsonschema, msgpack, numpy, aioquic, yourdfpy' 2>/dev/null; then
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

# Each step says how long it took, so a slow CI run shows where its time went.
step() {
  local t0; t0=$(date +%s)
  echo; echo "==> $*"
  "$@"
  echo "<== $(( $(date +%s) - t0 )) s: $*"
}

# The NAO V6 build of the agent: Intel Atom E3845 (Silvermont: SSE4.2, no AVX), statically linked against
# glibc (Debian's libc6-dev has libc.a) because the robot's glibc is older than the build machine's. No
# simulator. Its own target dir, so the flags do not invalidate the normal build.
NAO_TARGET=x86_64-unknown-linux-gnu
NAO_TARGET_DIR=target/nao
nao_build() { # PROFILE
  [ -f /usr/lib/x86_64-linux-gnu/libc.a ] || {
    echo "x: installing libc6-dev (libc.a, for the static NAO build)" >&2
    DEBIAN_FRONTEND=noninteractive need_root apt-get install -y -qq libc6-dev >/dev/null
  }
  RUSTFLAGS="-C target-cpu=silvermont -C target-feature=+crt-static" \
    cargo build --locked -p agent --no-default-features --profile "$1" \
    --target "$NAO_TARGET" --target-dir "$NAO_TARGET_DIR"
}

case "${1:-help}" in
  run)
    shift
    # `./x run ARGS` and `./x run -- ARGS` both pass ARGS to the station (the README's form is the first).
    if [ "${1:-}" = "--" ]; then shift; fi
    ensure_system_packages
    cargo run --release --locked --bin station -- "$@"
    ;;
  agent)
    shift
    if [ "${1:-}" = "--" ]; then shift; fi
    ensure_system_packages
    cargo run --release --locked --bin agent -- "$@"
    ;;
  nao)
    ensure_system_packages
    step nao_build release
    step bash ci/check_nao_binary.sh "$NAO_TARGET_DIR/$NAO_TARGET/release/agent"
    step bash ci/check_systemd_unit.sh agent/deploy/nao-agent.service
    echo; echo "x nao: copy $NAO_TARGET_DIR/$NAO_TARGET/release/agent to the robot's /home/nao/bin/agent" \
      "and agent/deploy/nao-agent.service to its /etc/systemd/system/ (docs/agent.md)"
    ;;
  test)
    start=$(date +%s)
    step ensure_system_packages
    step ensure_python_packages
    step ensure_node_packages
    step cargo fmt --all --check
    step python3 ci/dependency_guard.py --self-test
    step python3 ci/dependency_guard.py --manifest-path Cargo.toml
    step cargo clippy --workspace --all-targets --locked -- -D warnings
    # Integration tests run the real binaries (agent, station, sim) from target/debug.
    step cargo build --workspace --bins --locked
    step cargo test --workspace --locked
    # The vendored rapier's own unit tests (vendor/rapier3d/PATCHED.md, "Tests of the patch": the sparse,
    # tree and batched paths against upstream's dense one), in the crate's own lock file and target.
    step cargo test --manifest-path vendor/rapier3d/Cargo.toml --lib --locked --target-dir target/vendor-rapier3d
    RUSTDOCFLAGS="-D warnings" step cargo doc --workspace --no-deps --locked
    # CI only proves the benchmarks build; the dev profile reuses the test build's (optimised) dependencies
    # instead of a second, release build of the whole workspace. Measure with plain `cargo bench`.
    step cargo bench --workspace --locked --no-run --profile dev
    # The NAO build, checked (static, runs, no AVX) with less optimisation than `./x nao` ships, and its unit.
    step bash ci/check_nao_binary.sh --self-test
    step nao_build nao-check
    step bash ci/check_nao_binary.sh "$NAO_TARGET_DIR/$NAO_TARGET/nao-check/agent"
    step bash ci/check_systemd_unit.sh agent/deploy/nao-agent.service
    # Replays every fuzz corpus and fuzzes each target briefly (installs cargo-fuzz on first use).
    FUZZ_SECONDS="${FUZZ_SECONDS:-10}" step bash ci/fuzz.sh
    echo; echo "x test: all steps passed in $(( $(date +%s) - start )) s"
    ;;
  *)
    echo "usage: ./x run [station args]   open the station (loopback simulator when no --robot)"
    echo "       ./x test                  everything CI runs"
    echo "       ./x agent [agent args]    run the robot-side agent"
    echo "       ./x nao                   build the agent for a NAO V6 (static, Atom), check it and its unit"
    [ "${1:-help}" = help ] || exit 2
    ;;
esac
