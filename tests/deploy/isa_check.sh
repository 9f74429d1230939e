#!/usr/bin/env bash
# Checks that a portable build's binary holds AVX / AVX2 / AVX-512 code only where the kernel sets
# dispatch to it (common/nn/isa.h), so it runs on any x86-64 CPU: every instruction with a VEX or
# EVEX mnemonic (v...) must lie in a function whose demangled name names its set, "avx512" (any
# instruction) or "avx2" (no zmm, mask or xmm16-31 register: nothing AVX-512). The kernel sets'
# code is all templates on simd::Avx512 / simd::Avx2 or in namespaces avx512 / avx2, so a
# function of theirs that the linker picked for baseline code (an inline function of a header
# compiled with two ISAs' flags) shows up here under its baseline name.
#
# Usage: isa_check.sh BINARY. Exit 0 clean, 1 with the offending functions listed.
set -euo pipefail
binary="$1"
command -v objdump > /dev/null || { echo "isa_check: objdump not found (binutils)"; exit 1; }
objdump -d -C --no-show-raw-insn "$binary" | awk '
  /^[0-9a-f]+ <.*>:$/ {
    fn = substr($0, index($0, "<") + 1); fn = substr(fn, 1, length(fn) - 2)
    lower = tolower(fn)
    allow = (lower ~ /avx512/) ? 2 : (lower ~ /avx2/) ? 1 : 0
    next
  }
  /^ *[0-9a-f]+:\t/ {
    split($0, parts, "\t"); insn = parts[2]
    if (insn !~ /^v/) next
    if (allow == 2) next
    evex = (insn ~ /%zmm|%k[0-7]|%[xy]mm(1[6-9]|2[0-9]|3[01])/)
    if (allow == 1 && !evex) next
    kind = evex ? "AVX-512" : "AVX"
    if (!(fn in seen)) { seen[fn] = 1; n++; printf "%s code in %s: %s\n", kind, fn, insn }
  }
  END {
    if (n > 0) { printf "isa_check: %d function(s) outside the kernel sets use AVX / AVX-512\n", n; exit 1 }
    print "isa_check: no AVX / AVX-512 instruction outside the dispatched kernel sets"
  }'
