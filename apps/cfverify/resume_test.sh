#!/usr/bin/env bash
# End-to-end test of checkpoints (docs/verification.md, "Checkpoints and --resume"): kills
# `cfverify verify` midway with SIGKILL, SIGTERM and SIGINT, continues it with --resume and
# compares the result directory with an uninterrupted run's, byte for byte.
#   resume_test.sh CFVERIFY_BINARY DATA_DIR
# Prints one line per check and closes with "N passed, N failed".
set -u
# Job control: background jobs get their own process group and keep SIGINT's default action
# (a non-interactive shell starts them with SIGINT ignored).
set -m
bin=$1
data=$2
scenario=$data/scenarios/test/cube_in_corner_handmade.yaml
journal_name=.cfverify-checkpoint.jsonl
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0

# check NAME CONDITION_EXIT_CODE [DETAIL]: counts and prints one check.
check() {
  if [ "$2" -eq 0 ]; then
    passed=$((passed + 1))
    echo "PASS $1"
  else
    failed=$((failed + 1))
    echo "FAIL $1${3:+: $3}"
  fi
}

# A key's value in result.json's "counts" or "reasons" (keys are unique there).
count_of() { grep -Eo "\"$2\": [0-9]+" "$1/result.json" | tail -1 | grep -Eo '[0-9]+$'; }

# Complete lines of a journal (0 when there is none yet).
journal_lines() { if [ -f "$1" ]; then wc -l <"$1"; else echo 0; fi; }

# The same result directory: result.json, graph.dot and every CSV (witnesses and joins).
same_results() {
  local a=$1 b=$2 f
  cmp -s "$a/result.json" "$b/result.json" || return 1
  cmp -s "$a/graph.dot" "$b/graph.dot" || return 1
  diff -rq "$a/arcs" "$b/arcs" >/dev/null || return 1
  diff -rq "$a/joins" "$b/joins" >/dev/null || return 1
  for f in "$a"/arcs/*.csv "$a"/joins/*.csv; do
    [ -e "$f" ] || continue
    cmp -s "$f" "$b/$(basename "$(dirname "$f")")/$(basename "$f")" || return 1
  done
  return 0
}

# ---- The uninterrupted run ----
A=$tmp/A
"$bin" verify "$scenario" -o "$A" 2>"$tmp/A.log"
check uninterrupted_run $? "$(tail -3 "$tmp/A.log")"
[ -f "$A/result.json" ]
check uninterrupted_result $?
[ ! -e "$A/$journal_name" ]
check uninterrupted_journal_removed $?
nodes=$(count_of "$A" nodes)
checked=$(($(count_of "$A" feasible_arcs) + $(count_of "$A" infeasible_arcs) -
  $(count_of "$A" infeasible_node)))
full=$((1 + nodes + checked))    # header, every node, every arc check: a finished journal
want=$((1 + nodes + 1))          # kill once at least one arc result is in
echo "graph: $nodes nodes, $checked arc checks; a finished journal has $full lines"
[ "$checked" -ge 2 ]
check enough_arc_checks_to_stop_between $? "$checked"

# ---- Kill, check, resume, compare ----
B=$tmp/B
first=1
for sig in KILL TERM INT; do
  journal=$B/$journal_name
  "$bin" verify "$scenario" -o "$B" 2>"$tmp/B-$sig.log" &
  pid=$!
  lines=0
  deadline=$((SECONDS + 120))
  while kill -0 "$pid" 2>/dev/null && [ "$SECONDS" -lt "$deadline" ]; do
    lines=$(journal_lines "$journal")
    [ "$lines" -ge "$want" ] && break
    sleep 0.02
  done
  kill -s "$sig" "$pid" 2>/dev/null
  killed=$?
  wait "$pid"
  status=$?
  signo=$(kill -l "$sig")
  lines=$(journal_lines "$journal")
  # Midway: the process was alive and died of the signal, with some but not all results in.
  [ "$killed" -eq 0 ] && [ "$status" -eq $((128 + signo)) ]
  check "sig$sig: killed while running" $? "kill $killed, exit status $status (the run may have finished before it could be stopped)"
  [ "$lines" -ge "$want" ] && [ "$lines" -lt "$full" ]
  check "sig$sig: killed midway" $? "$lines complete journal lines, wanted $want to $((full - 1))"
  # Nothing half-written: the journal, and the previous complete result directory or none.
  leftovers=$(cd "$B" && ls -A | grep -e '\.tmp-')
  [ -z "$leftovers" ]
  check "sig$sig: no temporary files" $? "$leftovers"
  if [ $first = 1 ]; then
    [ "$(cd "$B" && ls -A)" = "$journal_name" ]
    check "sig$sig: only the journal, no result.json yet" $? "$(cd "$B" && ls -A | tr '\n' ' ')"
  else
    same_results "$A" "$B"
    check "sig$sig: the old result directory is intact" $?
  fi
  arcs_in=$((lines - 1 - nodes))
  if [ "$sig" = KILL ]; then
    # As if the kill had cut a write: a partial last record, which resuming must drop.
    printf '{"type":"arc","from":1,"to":5,"status":"feas' >>"$journal"
  fi
  if [ "$sig" = TERM ]; then
    # Other options: the journal does not fit them.
    out=$("$bin" verify "$scenario" -o "$B" --resume --seed 5 2>&1)
    code=$?
    [ "$code" -eq 2 ] && grep -q "$journal_name was written for other inputs (scenario, graph or options changed); remove it or drop --resume" <<<"$out"
    check "sig$sig: a journal of other options is refused" $? "exit $code: $out"
  fi
  "$bin" verify "$scenario" -o "$B" --resume 2>"$tmp/B-$sig-resume.log"
  check "sig$sig: resumed run" $? "$(tail -3 "$tmp/B-$sig-resume.log")"
  grep -q "resumed $nodes node and $arcs_in arc results" "$tmp/B-$sig-resume.log"
  check "sig$sig: reused $nodes node and $arcs_in arc results" $? \
    "$(grep resumed "$tmp/B-$sig-resume.log")"
  if [ "$sig" = KILL ]; then
    grep -q "ignored .* bytes from line $((lines + 1)) " "$tmp/B-$sig-resume.log"
    check "sig$sig: the partial record was dropped" $? "$(grep note "$tmp/B-$sig-resume.log")"
  fi
  same_results "$A" "$B"
  check "sig$sig: result.json and the CSVs equal the uninterrupted run's" $?
  [ ! -e "$journal" ] && [ -z "$(cd "$B" && ls -A | grep '^\.tmp-')" ]
  check "sig$sig: journal removed, no staging folder left" $?
  first=0
done

# ---- Without --resume a journal is not used: the run starts over ----
"$bin" verify "$scenario" -o "$B" 2>"$tmp/B-kill2.log" &
pid=$!
while kill -0 "$pid" 2>/dev/null && [ "$(journal_lines "$B/$journal_name")" -lt "$want" ]; do
  sleep 0.02
done
kill -s KILL "$pid" 2>/dev/null
wait "$pid"
"$bin" verify "$scenario" -o "$B" 2>"$tmp/B-again.log"
code=$?
[ "$code" -eq 0 ] && ! grep -q resumed "$tmp/B-again.log" && same_results "$A" "$B" &&
  [ ! -e "$B/$journal_name" ]
check no_resume_starts_over $? "exit $code"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
