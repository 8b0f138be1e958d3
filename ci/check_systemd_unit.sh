#!/usr/bin/env bash
# Checks agent/deploy/nao-agent.service with `systemd-analyze verify` (Debian package systemd). The unit's
# binary lives on the robot (/home/nao/bin/agent), so a copy is verified with that path replaced by an
# executable that exists here; everything else is verified as shipped. `systemd-analyze verify` exits 0
# even for lines it ignores, so any message it prints fails the check.
set -euo pipefail
unit="${1:-agent/deploy/nao-agent.service}"
if ! command -v systemd-analyze >/dev/null 2>&1; then
  echo "check_systemd_unit: systemd-analyze is not installed (Debian package systemd): $unit NOT verified" >&2
  exit 0
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
copy="$scratch/$(basename "$unit")"
sed 's#^ExecStart=/home/nao/bin/agent #ExecStart=/bin/true #' "$unit" > "$copy"
grep -q '^ExecStart=/bin/true ' "$copy" || { echo "check_systemd_unit: $unit: no ExecStart=/home/nao/bin/agent line" >&2; exit 1; }
if ! messages=$(systemd-analyze verify "$copy" 2>&1) || [ -n "$messages" ]; then
  echo "check_systemd_unit: $unit:" >&2
  printf '%s\n' "$messages" >&2
  exit 1
fi
echo "check_systemd_unit: $unit verified by $(systemd-analyze --version | head -1)"
