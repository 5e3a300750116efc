#!/usr/bin/env bash
# Faults through the executable: interrupting and killing a running report and
# campaign, then restarting; a second SIGINT; an unwritable directory; a full disk (file
# size limit, and a small tmpfs where this machine lets us mount one); bad input files.
# Usage: faults_cli.sh VTOLVERIFY_EXE SOURCE_DIR WORK_DIR
set -uo pipefail
EXE="$1"
SRC="$2"
WORK="$3"
rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK" || exit 1
failures=0
check() {  # check DESCRIPTION CONDITION...
  local what="$1"
  shift
  if "$@"; then echo "ok   - $what"; else echo "FAIL - $what"; failures=$((failures + 1)); fi
}
now_ms() { date +%s%3N; }
# No NaN or infinity in any machine-readable output under DIR (CSV, JSON, gnuplot data).
no_nonfinite() {
  ! grep -rIilwE 'nan|-?inf|infinity' --include='*.csv' --include='*.json' --include='*.dat' "$1" 2>/dev/null | grep -q .
}
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
# stop_and_check WHAT PID SIGNAL STATUS: sends SIGNAL, checks the exit status and that the
# process ended within 1 s of the signal (the bound the guarantees state; measured about 25 ms).
stop_and_check() {
  local what="$1" pid="$2" sig="$3" want="$4" t0 rc took
  kill -"$sig" "$pid"
  t0=$(now_ms)
  wait "$pid"
  rc=$?
  took=$(($(now_ms) - t0))
  check "interrupted $what exits $want (got $rc)" test $rc -eq "$want"
  check "interrupted $what stops within 1 s (took $took ms)" test $took -lt 1000
}
# Waits until FILE holds a line matching PATTERN (at most 60 s).
wait_for() {
  for _ in $(seq 1 600); do grep -qE "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
  return 1
}

echo "# report: SIGINT after the first cell, then a restart"
"$EXE" report --out rep --T 10 >rep.out 2>rep.err &
pid=$!
wait_for rep.err '^\[ *1/32\]'
stop_and_check report $pid INT 130
check "report.json says incomplete" test "$(json rep/report.json "j['complete']")" = False
check "report.json has the finished cells" test "$(json rep/report.json "j['cells_done'] >= 1 and j['cells_done'] < 32")" = True
check "no findings on an incomplete grid" test "$(json rep/report.json "len(j['findings'])")" = 0
check "report.md is marked INCOMPLETE" grep -q 'INCOMPLETE: interrupted by signal 2' rep/report.md
check "report.html is marked INCOMPLETE" grep -q 'INCOMPLETE' rep/report.html
check "no NaN or inf in the interrupted report" no_nonfinite rep
"$EXE" report --out rep --T 2 --no-robustness --no-variants >rep2.out 2>rep2.err  # those: test_robustness, test_variants
rc=$?
check "restarted report completes (exit $rc, 0 or 4 without gnuplot)" test $rc -eq 0 -o $rc -eq 4
check "restarted report.json is complete" test "$(json rep/report.json "j['complete']")" = True
check "restarted report has its findings" test "$(json rep/report.json "len(j['findings']) > 0")" = True
check "no NaN or inf in the complete report" no_nonfinite rep
check "no table of the interrupted report survives (not_run.csv is its header)" test "$(wc -l <rep/not_run.csv)" = 1

echo "# report: a second SIGINT quits at once"
"$EXE" report --out rep3 --T 10 >rep3.out 2>rep3.err &
pid=$!
wait_for rep3.err 'threads|^\[ *1/32\]'
kill -INT $pid
sleep 0.005
kill -INT $pid 2>/dev/null
wait $pid
rc=$?
# Either the orderly stop or the second signal's _exit ends it, both with 130; which one
# wins is timing, so that the second signal exits at once is shown deterministically by
# test_faults (the_second_signal_exits_at_once_with_128_plus_signal).
check "second SIGINT exits 130 (got $rc)" test $rc -eq 130

echo "# report: SIGKILL leaves the previous report whole"
cp rep/report.md rep.md.before
"$EXE" report --out rep --T 10 >rep4.out 2>rep4.err &
pid=$!
wait_for rep4.err '^\[ *2/32\]'
kill -KILL $pid
wait $pid 2>/dev/null
check "report.md after SIGKILL is the previous complete one" cmp -s rep/report.md rep.md.before

echo "# tune: SIGINT during the first channel's search"
"$EXE" tune --no-certify --budget 1000000 --out tun >tun.out 2>tun.err &
pid=$!
sleep 1
stop_and_check tune $pid INT 130
check "tuned.toml is marked INCOMPLETE, naming the channels it keeps" \
  grep -q "^# INCOMPLETE: interrupted; the scenario's own gains kept on .*phi, theta, psi" tun/tuned.toml
check "the channels never searched print 'not run', not NO" grep -qE '^psi +not run ' tun.out
check "tune.md says which channel was not searched" grep -q 'Not searched' tun/tune.md
check "tune.json says searched: false" test "$(json tun/tune.json "[c['searched'] for c in j['channels']][3]")" = False

echo "# campaign: SIGINT, then a restart to the same rows as an uninterrupted campaign"
# 24 CVODE flights of 10 s: about 1 s in all (10 s under the sanitizers), long enough to be
# caught running.
printf '[simulation]\nT = 10.0\n' >base10.toml
cat >camp.toml <<'EOF'
[campaign]
name = "faults"
seed = 5
samples = 2
integrator = "cvode"
scenario = "base10.toml"
[axes]
t_s = [0.001, 0.002, 0.004, 0.005]
gain_scale = [0.5, 1.0, 1.5]
EOF
"$EXE" campaign --config camp.toml --out full --quiet --no-figures >full.out 2>&1
check "uninterrupted campaign exits 0" test $? -eq 0
"$EXE" campaign --config camp.toml --out cut --quiet --no-figures >cut.out 2>cut.err &
pid=$!
wait_for cut/runs.csv '^[0-9]+,'
# A second campaign on the same directory is refused while the first runs.
"$EXE" campaign --config camp.toml --out cut --quiet --no-figures >lock.out 2>lock.err
rc=$?
check "a second campaign on a running directory is refused (exit $rc)" test $rc -eq 2
check "the refusal says why" grep -q 'another vtolverify campaign is running' lock.err
stop_and_check campaign $pid TERM 143
check "campaign.md is marked incomplete" grep -q '\*\*Incomplete\*\*' cut/campaign.md
check "no interrupted run is recorded" test "$(grep -c ',interrupted,' cut/runs.csv)" = 0
check "no NaN or inf in the interrupted campaign" no_nonfinite cut
check "a cell with no run has no success rate (not 0)" python3 - cut/cells.csv <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
empty = [r for r in rows if r["runs"] == "0"]
sys.exit(0 if empty and all(r["success_rate"] == "" and r["band_hold_rate"] == "" for r in empty) else 1)
EOF
"$EXE" campaign --config camp.toml --out cut --quiet --no-figures >cut2.out 2>&1
check "resumed campaign exits 0" test $? -eq 0
rows() { python3 - "$1" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/runs.csv")))
for r in sorted(rows, key=lambda r: int(r["run"])):
    r.pop("wall_s"); r.pop("check")
    print(",".join(r.values()))
EOF
}
check "resumed rows equal the uninterrupted rows" test "$(rows cut)" = "$(rows full)"

echo "# campaign: SIGKILL mid-run, then a restart"
"$EXE" campaign --config camp.toml --out killed --quiet --no-figures >k.out 2>&1 &
pid=$!
wait_for killed/runs.csv '^[0-9]+,'
kill -KILL $pid
wait $pid 2>/dev/null
"$EXE" campaign --config camp.toml --out killed --quiet --no-figures >k2.out 2>&1
check "campaign resumed after SIGKILL exits 0" test $? -eq 0
check "rows after SIGKILL + restart equal the uninterrupted rows" test "$(rows killed)" = "$(rows full)"
check "no NaN or inf in the campaign outputs" no_nonfinite killed

echo "# a failing run is recorded, the campaign goes on"
cat >diverge.toml <<'EOF'
[campaign]
name = "diverge"
samples = 1
integrator = "rk4"
scenario = "short.toml"
[axes]
gain_scale = [1.0, -1.0]
EOF
# Gains (84) negated: k1 = +0.5 and lambda < 0, the sliding surfaces unstable; a position error
# passes the 0.5 m limit in about 0.25 s, while (84) itself stays within 0.1 m.
printf '[simulation]\nT = 10.0\ndivergence_limit = 0.5\n' >short.toml
"$EXE" campaign --config diverge.toml --out dv --quiet --no-figures >dv.out 2>&1
rc=$?
check "a campaign with a failing cell completes (exit $rc)" test $rc -eq 0
check "the failing run is recorded as diverged" grep -q '^1,.*,diverged,' dv/runs.csv
check "the other run is recorded as ok" grep -q '^0,.*,ok,' dv/runs.csv
check "no NaN or inf with a failed run" no_nonfinite dv

echo "# unwritable output directories"
"$EXE" simulate --out /proc/self/vtolverify-out --T 1 >uw.out 2>uw.err
rc=$?
check "uncreatable --out gives exit 2 (got $rc)" test $rc -eq 2
check "the message names the directory" grep -q "/proc/self/vtolverify-out" uw.err
"$EXE" campaign --config camp.toml --out /proc/self/vtolverify-out --quiet >uw2.out 2>uw2.err
rc=$?
check "uncreatable campaign --out gives exit 2 (got $rc)" test $rc -eq 2
check "the campaign message names the directory" grep -q "/proc/self/vtolverify-out" uw2.err
mkdir -p ro && chmod 555 ro
if [ "$(id -u)" -ne 0 ]; then
  "$EXE" simulate --out ro --T 1 >ro.out 2>ro.err
  rc=$?
  check "read-only --out gives exit 2 (got $rc)" test $rc -eq 2
  check "the message says it is not writable" grep -q "is not writable" ro.err
elif command -v setpriv >/dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups true 2>/dev/null; then
  cp "$EXE" ./vtv-copy && chmod 755 ./vtv-copy . 
  setpriv --reuid=65534 --regid=65534 --clear-groups ./vtv-copy simulate --out ro --T 1 >ro.out 2>ro.err
  rc=$?
  check "read-only --out (as nobody) gives exit 2 (got $rc)" test $rc -eq 2
  check "the message says it is not writable" grep -q "is not writable" ro.err
else
  echo "skip - read-only directory as root (no setpriv): /proc/self covers the case"
fi

echo "# a full disk: a file size limit"
"$EXE" simulate --out fs --T 2 >fs0.out 2>&1
cp fs/trajectory.csv fs.before
( ulimit -f 256; exec "$EXE" simulate --out fs --T 50 >fs.out 2>fs.err )
rc=$?
check "a write over the size limit exits 3 (got $rc)" test $rc -eq 3
check "the message names the file and the reason" grep -q "trajectory.csv': File too large" fs.err
check "the previous trajectory.csv is whole" cmp -s fs/trajectory.csv fs.before
check "no temporary is left" test -z "$(ls -A fs | grep '\.tmp')"
( ulimit -f 8; exec "$EXE" campaign --config camp.toml --out fsc --quiet --no-figures >fsc.out 2>fsc.err )
rc=$?
check "a campaign over the size limit exits 3 (got $rc)" test $rc -eq 3
check "the campaign message names runs.csv" grep -q "runs.csv" fsc.err
"$EXE" campaign --config camp.toml --out fsc --quiet --no-figures >fsc2.out 2>&1
check "the campaign resumes once there is room" test $? -eq 0
check "rows after the full disk equal the uninterrupted rows" test "$(rows fsc)" = "$(rows full)"

echo "# a full disk: a 1 MiB tmpfs (when this machine allows the mount)"
mkdir -p small
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=1m tmpfs small 2>/dev/null; then
  "$EXE" simulate --out small/run --T 50 >tm.out 2>tm.err
  rc=$?
  check "too little space is refused before the flight (exit $rc)" test $rc -eq 2
  check "the message gives the free space and the estimate" grep -q "MiB free, and trajectory.csv needs about" tm.err
  umount small
else
  echo "skip - tmpfs (mount not permitted here); the file size limit above covers a full disk"
fi

echo "# bad input files through the command line: exit 2 and a message naming the problem"
printf '' >empty.toml
printf '[simulation]\nT = 5\n\0\1' >binary.toml
printf '[simulation]\nplant = "hyb\xe9rid"\n' >latin1.toml
printf '[simulation]\nT = 1e400\n' >huge.toml
printf '[simulation]\nT = 5\nT = 6\n' >dup.toml
printf '[simulation]\nTT = 5\n' >unknown.toml
printf '[simulation\n' >malformed.toml
# Each file with the words its message must hold (the problem, and where).
declare -A says=(
  [empty]="empty.toml' is empty"
  [binary]="binary.toml' is a binary file, not TOML text (a NUL byte at line 3"
  [latin1]="latin1.toml' is not UTF-8 text (TOML must be): byte 0xE9 at line 2, column 13"
  [huge]="huge.toml:2: key 'simulation.T' has value 1e400, outside the range of a double"
  [dup]="dup.toml' is not valid TOML"
  [unknown]="unknown.toml:2: unknown key 'simulation.TT'"
  [malformed]="malformed.toml' is not valid TOML"
)
# refuses WHAT PHRASE COMMAND...: the command exits 2 and its message holds PHRASE.
refuses() {
  local what="$1" phrase="$2" rc
  shift 2
  "$@" >bad.out 2>bad.err
  rc=$?
  check "$what: exit 2 (got $rc)" test $rc -eq 2
  check "$what: the message says \"$phrase\"" grep -qF -- "$phrase" bad.err
}
for f in empty binary latin1 huge dup unknown malformed; do
  refuses "$f.toml" "${says[$f]}" "$EXE" simulate --config $f.toml --out bad
done
# A number flag out of range (CLI11 would turn it into inf without a word).
refuses "--T 1e400" "--T: '1e400' is not a finite number" "$EXE" simulate --T 1e400 --out bad
# The same defects in campaign files, where the keys are a campaign's.
printf '[campaign]\nname = "x"\n[axes]\nt_s = [1e400]\n' >camp_huge.toml
printf '[campaign]\nname = "x"\nnme = 1\n' >camp_unknown.toml
printf '[campaign]\nname = "x"\nname = "y"\n' >camp_dup.toml
cp empty.toml camp_empty.toml && cp binary.toml camp_binary.toml && cp latin1.toml camp_latin1.toml
cp malformed.toml camp_malformed.toml
declare -A csays=(
  [empty]="camp_empty.toml' is empty"
  [binary]="camp_binary.toml' is a binary file"
  [latin1]="camp_latin1.toml' is not UTF-8 text"
  [huge]="key 'axes.t_s' has value 1e400, outside the range of a double"
  [dup]="camp_dup.toml' is not valid TOML"
  [unknown]="unknown key 'campaign.nme'"
  [malformed]="camp_malformed.toml' is not valid TOML"
)
for f in empty binary latin1 huge dup unknown malformed; do
  refuses "campaign camp_$f.toml" "${csays[$f]}" "$EXE" campaign --config camp_$f.toml --out badc
done

echo "# $failures failure(s)"
[ $failures -eq 0 ]
