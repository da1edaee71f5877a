#!/usr/bin/env bash
# run_fuzzer.sh FUZZER SEED_CORPUS WORK_DIR [libFuzzer flags...]
# Runs a libFuzzer target on its seed corpus without writing into it: new inputs go to a fresh
# scratch corpus under WORK_DIR (removed afterwards), crash, leak and timeout inputs to
# WORK_DIR/artifacts/ (kept, with the command that reproduces them on stderr). Exits with the
# fuzzer's status (non-zero on any finding). Inputs are capped at 4096 bytes unless a flag says
# otherwise; a single input taking more than 10 s is a finding (-timeout).
set -euo pipefail
fuzzer=$1 seeds=$2 work=$3
shift 3
mkdir -p "$work/artifacts"
scratch=$(mktemp -d "$work/corpus.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
"$fuzzer" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" "$@" "$scratch" "$seeds"
