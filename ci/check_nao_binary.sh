#!/usr/bin/env bash
# Checks an agent binary built for the NAO V6 (`./x nao`): statically linked (the robot's glibc is older
# than any build machine's), it runs here (--version, --print-fingerprint), and no code outside run-time-
# dispatched functions uses AVX, which the robot's Atom E3845 (Silvermont: SSE4.2, no AVX) faults on.
#
#   ci/check_nao_binary.sh PATH-TO-AGENT
#   ci/check_nao_binary.sh --self-test     # proves the AVX scan fails on code compiled with -mavx2
#
# AVX here is any VEX/EVEX instruction (a `v` mnemonic other than the VMX ones) or any use of a ymm/zmm
# register. A static binary does contain some, in functions that are only entered after a CPUID check:
# glibc's IFUNC variants (memcpy_avx_unaligned, strlen_evex, __sin_fma, ...), ring's assembly and the
# chacha20 crate's avx2 backend. They are allowed by name: a name that says which instruction set it needs
# (avx, evex, fma), and ring's AES-GCM functions, which ring calls only when CPUID reports AVX and MOVBE.
# Code the compiler generated for the target (target-cpu=silvermont) must have none; a wrong target-cpu
# puts AVX into ordinary functions and fails this check.
set -euo pipefail

allowed='(avx|evex|AVX|_fma4?$|^(ring_core_[0-9_]+_)?_?(_aesni_ctr32_6x|_aesni_ctr32_ghash_6x|aesni_gcm_encrypt|aesni_gcm_decrypt)$)'

# Prints "allowed|FORBIDDEN COUNT FUNCTION" for every function with AVX instructions in $1.
avx_report() {
  objdump -d --no-show-raw-insn "$1" | awk -v allowed="$allowed" '
    /^[0-9a-f]+ <.*>:$/ { name = $2; gsub(/^<|>:$/, "", name); next }
    /^ +[0-9a-f]+:\t/ {
      split($0, parts, "\t"); split(parts[2], words, " "); mnemonic = words[1]
      vex = mnemonic ~ /^v/ && mnemonic !~ /^(verr|verw|vmcall|vmlaunch|vmresume|vmxoff|vmxon|vmread|vmwrite|vmptrld|vmptrst|vmclear|vmfunc)$/
      if (vex || parts[2] ~ /%[yz]mm[0-9]/) count[name]++
    }
    END { for (n in count) printf "%s %d %s\n", (n ~ allowed ? "allowed" : "FORBIDDEN"), count[n], n }'
}

# Fails (naming the functions) if $1 has AVX outside the allowed functions.
check_avx() {
  local report forbidden
  report=$(avx_report "$1")
  forbidden=$(printf '%s\n' "$report" | grep '^FORBIDDEN' | sort -k2 -nr || true)
  if [ -n "$forbidden" ]; then
    echo "check_nao_binary: $1: AVX instructions outside run-time-dispatched functions" \
      "($(printf '%s\n' "$forbidden" | wc -l) functions; count and name of the first 20):" >&2
    printf '%s\n' "$forbidden" | head -20 | cut -d' ' -f2- >&2
    return 1
  fi
  allowed_functions=$(printf '%s\n' "$report" | grep -c '^allowed' || true)
}

if [ "${1:-}" = --self-test ]; then
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
  printf 'void scale(float *x, int n) { for (int i = 0; i < n; i++) x[i] *= 3.0f; }\nint main(void) { return 0; }\n' \
    > "$scratch/scale.c"
  cc -O3 -mavx2 -c "$scratch/scale.c" -o "$scratch/avx2.o"
  cc -O3 -march=silvermont -c "$scratch/scale.c" -o "$scratch/silvermont.o"
  if check_avx "$scratch/avx2.o" 2>"$scratch/messages"; then
    echo "check_nao_binary --self-test: code compiled with -mavx2 passed the AVX check" >&2; exit 1
  fi
  grep -q 'scale' "$scratch/messages" || { echo "check_nao_binary --self-test: the failure does not name scale()" >&2; exit 1; }
  check_avx "$scratch/silvermont.o"
  echo "check_nao_binary --self-test: -mavx2 code refused (naming scale), -march=silvermont code passed"
  exit 0
fi

binary="${1:?usage: ci/check_nao_binary.sh PATH-TO-AGENT | --self-test}"
fail() { echo "check_nao_binary: $binary: $*" >&2; exit 1; }
[ -x "$binary" ] || fail "not an executable file"

description=$(file -b "$binary")
case "$description" in
  *"statically linked"* | *"static-pie linked"*) ;;
  *) fail "not statically linked: file says: $description" ;;
esac
if readelf -l "$binary" | grep -q INTERP; then
  fail "has a program interpreter (PT_INTERP): it would need the robot's dynamic loader"
fi
if readelf -d "$binary" 2>/dev/null | grep -q NEEDED; then
  fail "needs shared libraries: $(readelf -d "$binary" | grep NEEDED | tr -s ' ')"
fi

version=$("$binary" --version) || fail "--version failed"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fingerprint=$("$binary" --print-fingerprint --config-dir "$scratch") || fail "--print-fingerprint failed"
[ ${#fingerprint} -eq 64 ] || fail "--print-fingerprint printed '$fingerprint', not a 64-digit fingerprint"

check_avx "$binary" || exit 1
echo "check_nao_binary: $binary: $description"
echo "check_nao_binary: runs here ($version, fingerprint ${fingerprint:0:16}...); no AVX outside" \
  "$allowed_functions run-time-dispatched functions"
