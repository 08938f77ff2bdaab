#!/bin/bash
# Runs the libFuzzer targets (tests/fuzz) for a bounded time each on their committed
# corpus and regression inputs, two at a time by default; fails when any target finds a
# crash, a sanitizer report, a leak, a timeout or an out-of-memory. Needs the build of
# `tools/sanitize.sh address` (dir build-asan), which it makes when missing.
#
#   tools/fuzz.sh [TARGET...]          default: every target (fuzz_*)
#   FUZZ_SECONDS=60    time per target
#   FUZZ_JOBS=2        targets run at once
#   FUZZ_BUILD=build-asan
#   FUZZ_MEMORY_MB=2048 memory per input (resident size and any one allocation)
#   FUZZ_SEED=1        libFuzzer's seed: the same binary, corpus and seed try the same inputs
#                      in the same order (what a run reaches still depends on the time)
#   FUZZ_OUT=DIR       logs, new inputs and crash artifacts (default: a temporary folder)
#   FUZZ_MERGE=1       afterwards, merge the new inputs that add coverage into the committed
#                      corpus (tests/fuzz/corpus/<target>); never done otherwise
#
# New inputs go to FUZZ_OUT/<target>/new (the first corpus folder, which libFuzzer writes
# to); tests/fuzz/corpus/<target> and tests/fuzz/regressions/<target> are only read.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

seconds="${FUZZ_SECONDS:-60}"
jobs="${FUZZ_JOBS:-2}"
build="${FUZZ_BUILD:-build-asan}"
out="${FUZZ_OUT:-$(mktemp -d /tmp/depthsim_fuzz.XXXXXX)}"
# Memory per input (resident size and single allocations), MB: a runaway allocation fails.
mem_mb="${FUZZ_MEMORY_MB:-2048}"

if [ $# -gt 0 ]; then
    targets=("$@")
else
    mapfile -t targets < <(cd tests/fuzz && ls fuzz_*.cpp | grep -v fuzz_support | sed 's/\.cpp$//')
fi
if [ ! -f "$build/build.ninja" ]; then
    DEPTHSIM_SANITIZE_BUILD_ONLY=1 ./tools/sanitize.sh address
fi
cmake --build "$build" --parallel "$(nproc)" --target "${targets[@]}"

# libFuzzer's own limits make a runaway allocation (-malloc_limit_mb, -rss_limit_mb) or
# loop (-timeout, seconds per input) a failure, as a crash is.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:print_stacktrace=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0"

run_target() {
    local t=$1 name=${1#fuzz_}
    local dir="$out/$t"
    mkdir -p "$dir/new" "$dir/artifacts"
    local corpora=("$dir/new" "$root/tests/fuzz/corpus/$name")
    [ -d "$root/tests/fuzz/regressions/$name" ] && corpora+=("$root/tests/fuzz/regressions/$name")
    local dict=()
    [ -f "$root/tests/fuzz/dicts/$name.dict" ] && dict=("-dict=$root/tests/fuzz/dicts/$name.dict")
    # OpenImageIO's PNG reader leaks a message on truncated files (tests/sanitizers/lsan.supp);
    # the suppression needs whole stacks through its frame-pointer-less code.
    local asan=$ASAN_OPTIONS
    case $name in png | score_map) asan="$asan:fast_unwind_on_malloc=0" ;; esac
    local rc=0
    ASAN_OPTIONS=$asan "$root/$build/tests/fuzz/$t" -max_total_time="$seconds" -rss_limit_mb="$mem_mb" \
        -malloc_limit_mb="$mem_mb" -timeout=10 -seed="${FUZZ_SEED:-1}" -print_final_stats=1 -close_fd_mask=1 \
        -artifact_prefix="$dir/artifacts/" "${dict[@]}" "${corpora[@]}" >"$dir/log" 2>&1 || rc=$?
    echo "$rc" >"$dir/rc"
}

summary() {
    local t=$1 dir="$out/$1"
    local rc execs rate cov ft artifacts
    rc=$(cat "$dir/rc")
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log" | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$dir/log" | tail -1 | cut -d' ' -f2)
    ft=$(grep -o 'ft: [0-9]*' "$dir/log" | tail -1 | cut -d' ' -f2)
    artifacts=$(find "$dir/artifacts" -type f | wc -l)
    printf '%-28s execs %-10s exec/s %-7s cov %-6s ft %-7s crashes %s  exit %s\n' "$t" \
        "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$artifacts" "$rc"
    if [ "$rc" != 0 ] || [ "$artifacts" != 0 ]; then
        echo "  FAILED: $dir/log; inputs:" $(find "$dir/artifacts" -type f)
        grep -m3 -E 'ERROR: |SUMMARY: |deadly signal|uncaught|out-of-memory|timeout' "$dir/log" |
            sed 's/^/  /'
        return 1
    fi
}

echo "fuzz: ${#targets[@]} targets, ${seconds} s each, ${jobs} at a time, output in $out"
running=0
for t in "${targets[@]}"; do
    if [ ! -x "$build/tests/fuzz/$t" ]; then
        echo "fuzz: no target $build/tests/fuzz/$t" >&2
        exit 2
    fi
    run_target "$t" &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then
        wait -n || true
        running=$((running - 1))
    fi
done
wait

failed=0
for t in "${targets[@]}"; do summary "$t" || failed=1; done

if [ "${FUZZ_MERGE:-0}" = 1 ]; then
    for t in "${targets[@]}"; do
        "$root/$build/tests/fuzz/$t" -merge=1 "$root/tests/fuzz/corpus/${t#fuzz_}" "$out/$t/new" \
            >"$out/$t/merge.log" 2>&1
        echo "fuzz: merged $t: $(grep -o 'added [0-9]* new units' "$out/$t/merge.log" || true)"
    done
fi
if [ "$failed" != 0 ]; then
    echo "fuzz: FAILED (logs and crashing inputs in $out)"
    exit 1
fi
echo "fuzz: ok"
