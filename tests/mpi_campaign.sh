#!/usr/bin/env bash
# The same campaign on 2 MPI processes and on 2 threads gives identical runs.csv rows once
# sorted by run index, wall_s and the row checksum (which covers wall_s) aside.
# Usage: mpi_campaign.sh VTOLVERIFY_EXE CAMPAIGN_TOML WORK_DIR
set -euo pipefail
exe="$1" campaign="$2" work="$3"
rm -rf "$work" && mkdir -p "$work"
# CI runs as root; OpenMPI refuses that unless told. Shared memory and loopback only.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader,tcp
export OMPI_MCA_rmaps_base_oversubscribe=1
# Under the sanitizer build: OpenMPI's dlopen'ed components keep allocations until exit,
# which LeakSanitizer reports from unloaded (unnamed) modules that no suppression can
# name; leak checking is off for this test only (ASan and UBSan stay on).
export ASAN_OPTIONS="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}detect_leaks=0"
mpirun -np 2 "$exe" campaign --mpi --config "$campaign" --out "$work/mpi" --quiet --no-figures
"$exe" campaign --config "$campaign" --out "$work/threads" --jobs 2 --quiet --no-figures
strip() { awk -F, 'BEGIN { OFS = "," } NR > 1 { NF -= 2; print }' "$1" | sort -t, -k1,1n; }
strip "$work/mpi/runs.csv" > "$work/mpi.rows"
strip "$work/threads/runs.csv" > "$work/threads.rows"
n=$(wc -l < "$work/mpi.rows")
expected=$(( 2 * 3 * 2 ))
if [ "$n" -ne "$expected" ]; then
  echo "FAIL: MPI campaign recorded $n rows, expected $expected"; exit 1
fi
if ! cmp -s "$work/mpi.rows" "$work/threads.rows"; then
  echo "FAIL: MPI and threaded rows differ:"; diff "$work/mpi.rows" "$work/threads.rows" | head -20; exit 1
fi
# The rows must not all be alike (the random effects are live).
if [ "$(cut -d, -f34 "$work/mpi.rows" | sort -u | wc -l)" -lt 6 ]; then
  echo "FAIL: too few distinct max position errors: the random effects look inactive"; exit 1
fi
echo "OK: $n rows identical on 2 MPI processes and 2 threads"
