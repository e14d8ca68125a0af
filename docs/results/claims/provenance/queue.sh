#!/usr/bin/env bash
# The job queue of issue 26's blocks: runs the lines of a queue file
# ("EXPERIMENT_FILE JOB_ID" each, '#' comments) two at a time, one thread
# each (counted over every queue running), with a frozen binary, from the
# project directory. Every start and
# end goes to jobs.log beside this script (UTC time, exit code). A job
# already finished comes back from its experiment's archive in seconds; an
# interrupted one resumes from its checkpoint under results/. Nice 19, so
# that builds and tests on the same machine come first.
#
#   bash docs/results/claims/provenance/queue.sh BINARY QUEUE_FILE [SLOTS]
set -uo pipefail
bin=$(readlink -f "$1")
queue=$(readlink -f "$2")
slots=${3:-2}
here=$(cd "$(dirname "$0")" && pwd)
log="$here/jobs.log"
cd "$here/../../../.."
stamp() { date -u +%F' '%T; }
run_one() {
  local file=$1 job=$2
  echo "$(stamp) start $file $job ($(basename "$bin"))" >>"$log"
  nice -n 19 "$bin" experiment "$file" --job "$job" --threads 1 \
    >"results/queue-$(echo "$file-$job" | tr '/' '_').log" 2>&1
  # The job's exit code, kept before $(stamp) runs: until session 21 the
  # line read $? after it, so every "end rc=" in jobs.log before then is
  # stamp's 0, a kill's too (the job's own log and final.json tell).
  local rc=$?
  echo "$(stamp) end rc=$rc $file $job" >>"$log"
}
mkdir -p results
running() { pgrep -fc '/gaitlab-[0-9a-f]+ experiment ' || true; }
# One queue at a time counts and starts (the lock on results/.queue.lock),
# holding the lock until its job's process is there to be counted, so that
# two queues never take one free slot together. The jobs do not inherit it.
exec 9>results/.queue.lock
grep -v '^\s*#' "$queue" | grep -v '^\s*$' | while read -r file job; do
  # Slots are counted over every queue's jobs (frozen binaries are named
  # gaitlab-COMMIT), so a second queue waits for the first one's jobs.
  flock 9
  while [ "$(running)" -ge "$slots" ]; do sleep 20; done
  before=$(running)
  run_one "$file" "$job" 9>&- &
  for _ in $(seq 100); do
    { [ "$(running)" -gt "$before" ] || ! kill -0 $! 2>/dev/null; } && break
    sleep 0.2
  done
  flock -u 9
  sleep 2
done
wait
