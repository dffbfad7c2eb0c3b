#!/usr/bin/env bash
# Mutation testing of lamina-core's CPU references and image metrics: cargo-mutants changes the
# code (an operator, a comparison, a function body) one mutant at a time and runs lamina-core's
# unit tests against each; a mutant the tests still pass on is "missed". Not part of CI: a full
# run rebuilds lamina-core once per mutant (tens of minutes on two cores).
#
# Run from anywhere:
#
#     scripts/mutants.sh                     # every file below
#     scripts/mutants.sh crates/lamina-core/src/metrics.rs   # one file (or several)
#
# Environment:
#     TIMEOUT=60    seconds one mutant's tests may run before it counts as a timeout (the unit
#                   tests take about 5 s)
#     MIN_SCORE=90  the lowest caught share, in percent, that passes
#     COPY=1        mutate copies of the tree in a temporary folder, JOBS at a time, each built
#                   from scratch, instead of the work tree (the default, below)
#     JOBS=1        with COPY=1: copies built and tested at once
#     SHARD=K/N     test only every N-th mutant, starting at the K-th (0-based; a sample, for
#                   a quick estimate of a file's score)
#     OUT=DIR       where mutants.out/ is written (default: $CARGO_TARGET_DIR or target, then
#                   /mutants)
#
# By default the mutants are made in the work tree itself (cargo-mutants --in-place: it puts
# each file back after its mutants and on Ctrl-C; after a killed run, check `git status`), so
# that they reuse the tree's build: lamina-core is built at opt-level 1 (instead of the dev
# profile's 3) with incremental compilation, which takes a mutant's rebuild from about 45 s to
# about 2 s, and only its unit tests (`--lib`) run. Do not edit the tree while it runs. The
# incremental cache costs about 200 MB under the target dir. Never run two of these (or a
# build with the same settings) on one target dir at once: the test binary's name does not
# depend on the tree's path, so one run's build replaces the other's and its mutants are
# "missed" against unmutated code.
#
# Needs cargo-mutants: installed here if missing (`cargo install cargo-mutants --locked`).
#
# Counting: score = (caught + timeouts) / (caught + missed + timeouts). A timeout is a mutant
# under which the tests did not finish (an endless loop, e.g. a list walk that no longer stops
# at a cycle): the tests did not pass, so it counts as caught, and the script lists each one so
# that a slow but passing mutant can be told apart. Unviable mutants (those that do not compile)
# test nothing and are left out. Exits 1 below MIN_SCORE, 2 on a usage or tool error (a failing
# baseline included), 0 otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."

FILES=(
    crates/lamina-core/src/reference/mod.rs
    crates/lamina-core/src/reference/indirect.rs
    crates/lamina-core/src/reference/one_bounce.rs
    'crates/lamina-core/src/reference/one_bounce/**'
    crates/lamina-core/src/metrics.rs
)
if [ "$#" -gt 0 ]; then
    FILES=("$@")
fi
JOBS=${JOBS:-1}
TIMEOUT=${TIMEOUT:-60}
MIN_SCORE=${MIN_SCORE:-90}
OUT=${OUT:-${CARGO_TARGET_DIR:-target}/mutants}

if ! cargo mutants --version >/dev/null 2>&1; then
    echo "== cargo-mutants is missing: installing it (cargo install cargo-mutants --locked)"
    cargo install cargo-mutants --locked
fi
cargo mutants --version

args=(--package lamina-core --timeout "$TIMEOUT" --output "$OUT" --no-shuffle
    --cargo-arg=--lib)
if [ "${COPY:-0}" = 1 ]; then
    args+=(--jobs "$JOBS")
else
    args+=(--in-place --cargo-arg=--config=profile.dev.package.lamina-core.opt-level=1)
    export CARGO_INCREMENTAL=1
fi
if [ -n "${SHARD:-}" ]; then
    args+=(--shard "$SHARD" --sharding round-robin)
fi
for f in "${FILES[@]}"; do
    args+=(--file "$f")
done

mkdir -p "$OUT"
echo "== cargo mutants ${args[*]}"
# Exit codes of cargo-mutants: 0 all caught, 2 some missed, 3 some timed out, 4 the baseline
# failed; anything but 0, 2 and 3 is an error here.
set +e
cargo mutants "${args[@]}"
status=$?
set -e
if [ "$status" -ne 0 ] && [ "$status" -ne 2 ] && [ "$status" -ne 3 ]; then
    echo "cargo mutants failed (exit $status): see $OUT/mutants.out/log" >&2
    exit 2
fi

count() {
    local file="$OUT/mutants.out/$1.txt"
    if [ -f "$file" ]; then grep -c . "$file" || true; else echo 0; fi
}
caught=$(count caught)
missed=$(count missed)
unviable=$(count unviable)
timeouts=$(count timeout)
tested=$((caught + missed + timeouts))
echo
echo "caught $caught, missed $missed, timeouts $timeouts, unviable $unviable"
if [ "$tested" -eq 0 ]; then
    echo "no viable mutant was tested" >&2
    exit 2
fi
# Percent with one decimal, rounded down.
permille=$((1000 * (caught + timeouts) / tested))
echo "score: ($caught caught + $timeouts timeouts) / $tested = $((permille / 10)).$((permille % 10)) %" \
    "(threshold $MIN_SCORE %)"
if [ "$missed" -gt 0 ]; then
    echo "missed:"
    sed 's/^/    /' "$OUT/mutants.out/missed.txt"
fi
if [ "$timeouts" -gt 0 ]; then
    echo "timed out:"
    sed 's/^/    /' "$OUT/mutants.out/timeout.txt"
fi
if [ "$permille" -lt $((10 * MIN_SCORE)) ]; then
    echo "FAIL: below $MIN_SCORE % caught" >&2
    exit 1
fi
echo "ok: at least $MIN_SCORE % caught"
