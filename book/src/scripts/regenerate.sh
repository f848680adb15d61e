#!/usr/bin/env bash
# Regenerates the measured outputs the book includes (book/src/generated/) on this machine.
# Run from the repository root: bash book/src/scripts/regenerate.sh
# It runs the release binary several times (a few minutes on two cores) and writes the run
# directories (ppfc-out*, twisted-h*) into the repository root, like the commands in the book.
set -euo pipefail

out=book/src/generated
cargo build --release --features panoc
# Wherever cargo puts its builds (CARGO_TARGET_DIR, a configured target-dir, or ./target).
target_dir=$(cargo metadata --format-version 1 --no-deps |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
ppfc=$target_dir/release/ppfc

# `cmd TITLE ARGS...` prints "$ TITLE" then the Table II part of what the binary prints with ARGS.
cmd() {
  local title=$1
  shift
  echo "\$ $title"
  "$ppfc" "$@" | sed -n '/^Table II /,/^  max limit violation/p'
}

{
  echo '$ nproc'
  nproc
  echo "\$ grep -m1 'model name' /proc/cpuinfo"
  grep -m1 'model name' /proc/cpuinfo
  echo '$ rustc --version'
  rustc --version
} >"$out/machine.txt"

"$ppfc" simulate --print-config >book/src/default-config.toml
"$ppfc" simulate --out ppfc-out | sed -n '/^Table I /,$p' >"$out/default-run.txt"
cp ppfc-out/summary.json "$out/default-summary.json"

{
  cmd "cargo run --release -- simulate --quiet --solver pg-sqp --out ppfc-out-pg" \
    simulate --quiet --solver pg-sqp --out ppfc-out-pg
  echo
  cmd "cargo run --release -- simulate --quiet --solver clarabel-sqp --out ppfc-out-clarabel" \
    simulate --quiet --solver clarabel-sqp --out ppfc-out-clarabel
} >"$out/closed-loop-solvers.txt"

cmd "cargo run --release -- simulate --quiet --path ppfc-out/path.csv --out ppfc-out-csv" \
  simulate --quiet --path ppfc-out/path.csv --out ppfc-out-csv >"$out/csv-run.txt"
cmd "cargo run --release -- simulate --quiet --robot problems/kinematics/urdf/panda.urdf --out ppfc-out-urdf" \
  simulate --quiet --robot problems/kinematics/urdf/panda.urdf --out ppfc-out-urdf \
  >"$out/urdf-run.txt"

cmd "cargo run --release -- simulate --quiet --config problems/ppfc/scenarios/recommended.toml --out ppfc-out-recommended" \
  simulate --quiet --config problems/ppfc/scenarios/recommended.toml --out ppfc-out-recommended \
  >"$out/recommended-run.txt"

python3 book/src/scripts/twisted_path.py >twisted.csv
for h in 8 16 32; do
  "$ppfc" simulate --config book/src/scripts/twisted.toml --horizon "$h" --quiet --out "twisted-h$h" >/dev/null
done
{
  for h in 8 16 32; do
    echo "\$ python3 book/src/scripts/lateral_error.py twisted-h$h"
    python3 book/src/scripts/lateral_error.py "twisted-h$h"
  done
} >"$out/twisted-lateral.txt"

for h in 4 6 8 12; do
  "$ppfc" simulate --config book/src/scripts/ideal-plant.toml --horizon "$h" --quiet --out "ideal-h$h" >/dev/null
done
{
  for h in 4 6 8 12; do
    echo "\$ python3 book/src/scripts/lateral_error.py ideal-h$h"
    python3 book/src/scripts/lateral_error.py "ideal-h$h"
    python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); print("outcome:", s["outcome"], "after", s["cycles"], "cycles")' "ideal-h$h/summary.json"
  done
} >"$out/short-horizon-lateral.txt"

"$ppfc" bench --horizons 8 --states 20 >"$out/bench-h8.txt" 2>&1

cp ppfc-out/path.svg ppfc-out/errors.svg ppfc-out/layer_height.svg ppfc-out/solve_time.svg book/src/images/

# The OCP layer chapter's plot: its closed-loop doctest writes it into the temporary directory.
plot_dir=$(mktemp -d)
TMPDIR="$plot_dir" cargo test -q -p mpc-tests --doc MpcIn100Lines >/dev/null
cp "$plot_dir/unicycle-to-goal.svg" book/src/images/
rm -r "$plot_dir"
