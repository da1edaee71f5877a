#!/usr/bin/env bash
# Executor checks of `hinfcon campaign` (issue 19), run by CTest:
#   check_campaign.sh threads  HINFCON CAMPAIGN WORK            --threads 1 and --threads 2 agree
#   check_campaign.sh mpi      HINFCON CAMPAIGN WORK HINFCON_MPI MPIEXEC
#                                                               mpirun -n 2 agrees with --threads 1
#   check_campaign.sh restart  HINFCON CAMPAIGN WORK            killed (SIGKILL) after a few runs
#                                                               and restarted: the same table, and
#                                                               the journal's runs not recomputed
# "agree": table.csv, boundary.csv and summary.txt byte-identical.
set -euo pipefail
mode=$1 hinfcon=$2 campaign=$3 work=$4
rm -rf "$work" && mkdir -p "$work"

run() {  # run OUT [more args]: the reference executor
  local out=$1; shift
  "$hinfcon" campaign "$campaign" --out "$out" --quiet "$@" > "$out.log"
}

same() {  # same A B: the deterministic outputs of two runs are byte-identical
  for f in table.csv boundary.csv summary.txt; do
    if ! cmp -s "$1/$f" "$2/$f"; then
      echo "FAIL: $1/$f and $2/$f differ"; diff "$1/$f" "$2/$f" | head -20; exit 1
    fi
  done
  echo "ok: $1 and $2 agree ($(($(wc -l < "$1/table.csv") - 1)) rows)"
}

run "$work/ref" --threads 1
case $mode in
  threads)
    run "$work/t2" --threads 2
    same "$work/ref" "$work/t2"
    ;;
  mpi)
    hinfcon_mpi=$5 mpiexec=$6
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
      "$mpiexec" -n 2 "$hinfcon_mpi" campaign "$campaign" --out "$work/mpi" --quiet > "$work/mpi.log"
    grep -q "^executor 2 MPI ranks" "$work/mpi/executor.txt"
    same "$work/ref" "$work/mpi"
    ;;
  restart)
    total=$(($(wc -l < "$work/ref/journal.tsv") - 1))
    "$hinfcon" campaign "$campaign" --out "$work/cut" --threads 2 --quiet > /dev/null 2>&1 &
    pid=$!
    # Kill it once a third of the runs are in its journal.
    for _ in $(seq 1 600); do
      n=0
      [ -f "$work/cut/journal.tsv" ] && n=$(grep -c '^R1' "$work/cut/journal.tsv" || true)
      [ "$n" -ge $((total / 3)) ] && break
      sleep 0.05
    done
    kill -KILL "$pid"; wait "$pid" 2>/dev/null || true
    done_before=$(grep -c '^R1' "$work/cut/journal.tsv")
    [ "$done_before" -lt "$total" ] || { echo "FAIL: the campaign finished before the kill"; exit 1; }
    [ ! -e "$work/cut/table.csv" ] || { echo "FAIL: a table was written before the kill"; exit 1; }
    "$hinfcon" campaign "$campaign" --out "$work/cut" --threads 2 > "$work/cut.log" 2>&1
    grep -q "from the journal" "$work/cut.log"
    computed=$(sed -n 's/.* runs: \([0-9]*\) computed.*/\1/p' "$work/cut.log")
    echo "killed after $done_before of $total runs; the restart computed $computed"
    [ "$computed" -le $((total - done_before)) ] || { echo "FAIL: journal runs recomputed"; exit 1; }
    same "$work/ref" "$work/cut"
    ;;
  *) echo "unknown mode $mode"; exit 2 ;;
esac
