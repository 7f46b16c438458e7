#!/usr/bin/env bash
# Mutation testing with cargo-mutants (issue 31, item 5): does a test fail when a number's
# code is wrong?
#
#   ci/mutants.sh [diff] [BASE] [PATH...]  the mutants of the lines changed since BASE
#                                        (default HEAD~1; `git diff BASE` is what is mutated),
#                                        in the PATHs given (default every Rust file), each
#                                        against the tests that guard the files it touches
#   ci/mutants.sh module NAME [k/n]      a whole module (shard k of n), against its guards:
#                                        NAME is one of the keys of GUARDS below
#   ci/mutants.sh survivors FILE [NAME]  each mutant named in FILE (a `missed.txt` of a run)
#                                        against the whole suite, or against module NAME's
#                                        guards (a second pass over a module's survivors)
#
# Every mode builds with the release profile (`cargo test --release`'s: the core optimized,
# the layer above at opt-level 0), in a copy of the tree with its `target/` copied too (or in
# place, below), so each mutant rebuilds only what it touches (about 15 s on 2 cores). Results go to
# `mutants-<module>/mutants.out/` (caught.txt, missed.txt, unviable.txt, timeout.txt);
# docs/tests.md gives the catch rates measured so far. cargo-mutants is installed when missing (`cargo install cargo-mutants --locked`).
set -euo pipefail
cd "$(dirname "$0")/.."

# The test targets that guard each module (what a mutant of it is run against).
declare -A FILES=(
  [metrics]="core/src/metrics.rs"
  [stats]="core/src/stats.rs"
  [dynamics]="core/src/dynamics/*.rs"
  [nominal]="core/src/controller/nominal.rs"
  [chain-rules]="core/src/chain/weld.rs core/src/chain/limits.rs"
  [claims]="src/compare.rs src/compare/types.rs"
  [resolver]="src/resolve.rs src/resolved.rs src/preset.rs"
  [static-torque]="src/static_torque.rs"
)
# Functions of those files outside the module's concern, left out (cargo-mutants' -E regex on a
# mutant's name: `... in FN` for a mutant inside a function, `replace FN -> ...` for one of its
# whole body): compare.rs's setup, file naming, messages and driver are not its claims code.
declare -A EXCLUDE=(
  [claims]='(in|replace) (compare_setup|weights_name|log_path|log_path_trained|logs_note|compare)\b'
)
# `lib` is every package's own unit tests (`cargo test --lib`: the core's `#[cfg(test)]`
# modules, beside the code they test).
declare -A GUARDS=(
  [metrics]="lib metrics determinism claims sweep_settled run_report"
  [stats]="lib claims train_seeds sweep"
  [dynamics]="lib dynamics model arm_dynamics parity chain_engine_parity dynamics_alloc coulomb_twin"
  [nominal]="lib model smc chain_closed_loop nominal_file presets"
  [chain-rules]="lib chain chain_root chain_gripper chain_tip urdf_limits"
  [claims]="lib claims train_seeds reports"
  [resolver]="lib resolved presets executor baselines singular_reference engine_fields nominal_file chain_root run_report"
  [static-torque]="lib static_torque singular_reference"
)

command -v cargo-mutants >/dev/null || cargo install cargo-mutants --locked

# The guards are the root package's tests: with --test-workspace each `--test NAME` finds its
# target there (mutants of core/ included). ARMLAB_MUTANTS_IN_PLACE=1 mutates this tree in
# place (each mutant restored after it) and reuses its target/: for a checkout that nobody edits
# meanwhile, e.g. a `git worktree` of the commit under test; it saves the first full build that
# a copy needs (3.5 min on 2 cores).
# cargo-mutants 27.1's baseline ignores --test-workspace (it runs `cargo test -p armlab-core
# --test NAME`, which fails), so the baseline is skipped: the suite passing on the commit is the
# baseline (`cargo test --release` before this), and the timeouts are explicit.
common=(--workspace --test-workspace true --profile release --no-shuffle --baseline skip --timeout 600 --build-timeout 900)
if [[ ${ARMLAB_MUTANTS_IN_PLACE:-0} == 1 ]]; then common+=(--in-place); else common+=(--copy-target=true); fi
# ARMLAB_MUTANTS_LIST=1 lists the mutants a mode would test, and runs nothing.
if [[ ${ARMLAB_MUTANTS_LIST:-0} == 1 ]]; then common+=(--list); fi

# The guards of the files a diff touches: the union of their modules' targets, or none
# (the whole suite) when a touched file belongs to no module above.
guards_of_files() {
  local all="" f key hit
  for f in "$@"; do
    hit=""
    for key in "${!FILES[@]}"; do
      for g in ${FILES[$key]}; do
        # shellcheck disable=SC2053
        [[ $f == $g ]] && hit=$key
      done
    done
    if [[ -z $hit ]]; then echo ""; return; fi
    all="$all ${GUARDS[$hit]}"
  done
  echo "$all" | tr ' ' '\n' | sort -u | tr '\n' ' '
}

# The guards as arguments of every cargo command (`--cargo-arg`), so that a mutant builds only
# its guards' test binaries, not the suite's 70 (after `--` they would reach `cargo test` only,
# and its `--no-run` build would link them all).
test_args() {
  local t
  for t in $1; do
    if [[ $t == lib ]]; then printf '%s\n' --cargo-arg=--lib; else printf '%s\n' --cargo-arg=--test "--cargo-arg=$t"; fi
  done
  return 0
}

mode=${1:-diff}
case $mode in
  diff)
    base=${2:-HEAD~1}
    paths=("${@:3}")
    [[ ${#paths[@]} -gt 0 ]] || paths=('*.rs')
    diff=$(mktemp)
    git diff "$base" -- "${paths[@]}" >"$diff"
    files=$(git diff --name-only "$base" -- "${paths[@]}" | grep -E '^(src|core/src)/.*\.rs$' | grep -v '^src/main.rs$' || true)
    if [[ -z $files ]]; then echo "ci/mutants.sh: no Rust source changed since $base"; exit 0; fi
    guards=$(guards_of_files $files)
    echo "ci/mutants.sh: the lines changed since $base in: $files"
    echo "ci/mutants.sh: against ${guards:-the whole suite}"
    mapfile -t extra < <(test_args "$guards")
    exec cargo mutants "${common[@]}" --in-diff "$diff" "${extra[@]}"
    ;;
  module)
    name=${2:?"usage: ci/mutants.sh module NAME [k/n] (NAME: ${!FILES[*]})"}
    [[ -n ${FILES[$name]:-} ]] || { echo "ci/mutants.sh: no module '$name' (one of: ${!FILES[*]})" >&2; exit 2; }
    shard=()
    [[ -n ${3:-} ]] && shard=(--shard "$3")
    fileargs=()
    for g in ${FILES[$name]}; do fileargs+=(-f "$g"); done
    [[ -n ${EXCLUDE[$name]:-} ]] && fileargs+=(-E "${EXCLUDE[$name]}")
    mapfile -t extra < <(test_args "${GUARDS[$name]}")
    exec cargo mutants "${common[@]}" "${fileargs[@]}" "${shard[@]}" -o "mutants-$name${3:+-${3/\//of}}" "${extra[@]}"
    ;;
  survivors)
    list=${2:?"usage: ci/mutants.sh survivors mutants.out/missed.txt [NAME]"}
    name=${3:-}
    [[ -z $name || -n ${FILES[$name]:-} ]] || { echo "ci/mutants.sh: no module '$name' (one of: ${!FILES[*]})" >&2; exit 2; }
    # Each line of missed.txt is `file:line:col: description`, the mutant's whole name: each
    # is selected by it, anchored (the same description elsewhere in the file is not).
    re=()
    while IFS= read -r line; do
      [[ -z $line ]] && continue
      re+=(-F "^$(printf '%s' "$line" | sed 's/[][\\.^$*+?(){}|/]/\\&/g')\$")
    done <"$list"
    files=$(cut -d: -f1 "$list" | sort -u)
    fileargs=()
    for f in $files; do fileargs+=(-f "$f"); done
    if [[ -n $name ]]; then
      mapfile -t extra < <(test_args "${GUARDS[$name]}")
      exec cargo mutants "${common[@]}" "${fileargs[@]}" "${re[@]}" -o "mutants-survivors-$name" "${extra[@]}"
    fi
    # The whole suite per mutant: a longer timeout than a module's guards need.
    exec cargo mutants "${common[@]}" --timeout 3600 "${fileargs[@]}" "${re[@]}" -o mutants-survivors
    ;;
  *)
    echo "usage: ci/mutants.sh [diff [BASE] | module NAME [k/n] | survivors FILE [NAME]]" >&2
    exit 2
    ;;
esac
