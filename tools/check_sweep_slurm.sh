#!/usr/bin/env bash
# Runs a sweep whole, then as a 2-task Slurm array job on the local one-node cluster
# (tools/slurm-local.sh) with the scripts `thinning sweep slurm` writes, merged by a job that depends
# on the array (afterok), and checks that both results.csv are equal except the wall_seconds column
# (runs are deterministic). Prints a one-line verdict; exit 0 when equal, 1 on any difference or
# failure. The cluster is stopped on every exit; the work directory is kept when the check fails.
#
#   tools/check_sweep_slurm.sh BINARY SWEEP.toml
#
# Needs root (for tools/slurm-local.sh to install Slurm and munge) unless they are installed, and
# python3 (to compare the CSV files). $CHECK_SWEEP_TIMEOUT: seconds to wait for the array (default 300).
set -euo pipefail

[ $# = 2 ] || { echo "usage: $0 BINARY SWEEP.toml" >&2; exit 2; }
[ -x "$1" ] || { echo "check_sweep_slurm: $1 is not an executable" >&2; exit 2; }
[ -r "$2" ] || { echo "check_sweep_slurm: cannot read $2" >&2; exit 2; }
command -v python3 >/dev/null || { echo "check_sweep_slurm: python3 is needed to compare the CSV files" >&2; exit 2; }
bin=$(realpath "$1")
sweep=$(realpath "$2")
tools=$(cd "$(dirname "$0")" && pwd)
timeout=${CHECK_SWEEP_TIMEOUT:-300}

work=$(mktemp -d "${TMPDIR:-/tmp}/check-sweep-slurm.XXXXXX")
whole=$work/whole
# a space in the path: the generated scripts must quote it
onslurm="$work/on slurm"
started=$SECONDS

# Bash runs a trap only when the foreground command ends: the long steps run in the background
# under `wait`, which a signal interrupts, and an interrupted step is stopped here.
child=''
background() {
  local rc=0
  "$@" &
  child=$!
  wait "$child" || rc=$?
  child=''
  return "$rc"
}

cleanup() {
  local rc=$?
  if [ -n "$child" ]; then
    kill -TERM "$child" 2>/dev/null || true
    wait "$child" 2>/dev/null || true
  fi
  "$tools/slurm-local.sh" stop >/dev/null 2>&1 || echo "check_sweep_slurm: slurm-local.sh stop failed" >&2
  if [ "$rc" = 0 ]; then
    rm -rf "$work"
  else
    echo "check_sweep_slurm: work directory kept: $work" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

fail() {
  echo "check_sweep_slurm: FAILED: $*" >&2
  exit 1
}

# Run a command with its output in $work/NAME.log, shown only if it fails.
logged() {
  local name=$1
  shift
  local rc=0
  background "$@" >"$work/$name.log" 2>&1 || rc=$?
  if [ "$rc" != 0 ]; then
    cat "$work/$name.log" >&2
    fail "$name: '$*' exited $rc"
  fi
}

# (outside any array job this script might itself run in: those variables would make it a shard)
logged whole env -u SLURM_ARRAY_TASK_ID -u SLURM_ARRAY_TASK_MIN -u SLURM_ARRAY_TASK_COUNT \
  "$bin" sweep "$sweep" --out "$whole"
[ -s "$whole/results.csv" ] || fail "the whole sweep wrote no $whole/results.csv"

logged cluster "$tools/slurm-local.sh" start
eval "$("$tools/slurm-local.sh" env)"

logged slurm-scripts "$bin" sweep slurm "$sweep" --out "$onslurm" --array 2 --time 00:05:00 --cpus-per-task 1
for f in sweep.sbatch merge.sbatch; do
  [ -s "$onslurm/$f" ] || fail "'thinning sweep slurm' wrote no $onslurm/$f"
done
grep -q '^#SBATCH --array=0-1' "$onslurm/sweep.sbatch" || fail "sweep.sbatch has no '#SBATCH --array=0-1'"
# Slurm does not create the directory of a job's --output: a missing one fails every task
for f in sweep.sbatch merge.sbatch; do
  out=$(sed -nE 's/^#SBATCH +(--output[= ]|-o +)//p' "$onslurm/$f" | head -n1)
  out=${out#\"} out=${out%\"} out=${out#\'} out=${out%\'}
  if [ -n "$out" ] && [ ! -d "$(dirname "$out")" ]; then
    fail "$f writes its log to $out, and $(dirname "$out") does not exist"
  fi
done

# submitted from the work directory, so that logs without an --output land there
cd "$work"
array=$(sbatch --parsable "$onslurm/sweep.sbatch") || fail "sbatch sweep.sbatch"
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" "$onslurm/merge.sbatch") || fail "sbatch merge.sbatch"
merge=${merge%%;*}
background "$tools/slurm-local.sh" wait "$array" "$timeout" || fail "the array job $array did not complete"
background "$tools/slurm-local.sh" wait "$merge" 120 || fail "the merge job $merge did not complete"
[ -s "$onslurm/results.csv" ] || fail "the merge wrote no $onslurm/results.csv"

# Equal tables once wall_seconds (found by its header) is removed from both; else the first difference.
verdict=$(python3 - "$whole/results.csv" "$onslurm/results.csv" <<'EOF'
import csv, sys

def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or "wall_seconds" not in rows[0]:
        sys.exit(f"{path}: no header with a wall_seconds column")
    k = rows[0].index("wall_seconds")
    return [r[:k] + r[k + 1:] for r in rows]

whole, slurm = table(sys.argv[1]), table(sys.argv[2])
if whole[0] != slurm[0]:
    sys.exit(f"headers differ: {whole[0]} (whole) vs {slurm[0]} (Slurm)")
if len(whole) != len(slurm):
    sys.exit(f"{len(whole) - 1} runs (whole) vs {len(slurm) - 1} (Slurm)")
if len(whole) < 2:
    sys.exit("no runs in results.csv")
for n, (a, b) in enumerate(zip(whole[1:], slurm[1:]), start=1):
    for name, x, y in zip(whole[0], a, b):
        if x != y:
            sys.exit(f"row {n} (index {a[0]}), column {name}: {x!r} (whole) vs {y!r} (Slurm)")
print(f"{len(whole) - 1} runs x {len(whole[0])} columns equal (wall_seconds aside)")
EOF
) || fail "results.csv differ: see above"
echo "check_sweep_slurm: OK: $(basename "$sweep") on a 2-task Slurm array (job $array, merge $merge) equals the whole sweep: $verdict; $((SECONDS - started)) s"
