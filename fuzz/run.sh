#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 60), one after the other on one core.
# New inputs go to fuzz/target/corpus-work/<target> (not committed); the committed seeds in
# fuzz/corpus/<target> are read, not changed. A crash is written to fuzz/artifacts/<target>/
# and stops the script with libFuzzer's report.
# Needs cargo-fuzz (`cargo install cargo-fuzz`); the toolchain may be stable: the -Z flags that
# libFuzzer needs are allowed by RUSTC_BOOTSTRAP=1.
set -euo pipefail
SECONDS_PER_TARGET="${1:-60}"
cd "$(dirname "$0")"
export RUSTC_BOOTSTRAP=1
TARGETS=(config_toml grid_parsers checkpoint_reader)
# built once, then run directly (so edits of the sources during a run do not rebuild it)
cargo fuzz build -O --sanitizer none
BIN="target/$(rustc -vV | sed -n 's/^host: //p')/release"
for t in "${TARGETS[@]}"; do
    work="target/corpus-work/$t"
    mkdir -p "$work" "corpus/$t" "artifacts/$t"
    dict=()
    if [[ -f "dicts/$t.dict" ]]; then dict=(-dict="dicts/$t.dict"); fi
    echo "== $t: ${SECONDS_PER_TARGET}s"
    "$BIN/$t" -artifact_prefix="artifacts/$t/" -max_total_time="$SECONDS_PER_TARGET" \
        -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${dict[@]}" "$work" "corpus/$t"
done
