#!/usr/bin/env bash
# A session's start on a fresh machine (results/ and the frozen binaries
# gone): installs what gaitlab needs, rebuilds each queue's frozen binary
# from its commit in a worktree, puts back the unfinished jobs carry.sh
# saved, and starts the queues; each step is logged in machine.log. Safe to
# run again: what is there is kept.
#
#   bash docs/results/claims/provenance/start.sh [BIN_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../../.." && pwd)
bins=$(readlink -f "${1:-/work/sweepbin}")
# The queues that still have jobs: frozen binary's commit, queue file
# (queue-8.txt, f_refit_placebo, finished in session 20; queue-6.txt was
# reordered into queue-9.txt in session 21, queue-9.txt into queue-10.txt, and that into queue-11.txt.)
# (queue-7.txt, f_refit's seeds 6-10 with gaitlab-d87aca8, joined after
# queue-11.txt's block c finished in session 21; the two share the slots.)
QUEUES="b2cf078:queue-11.txt d87aca8:queue-7.txt"
# The frozen binaries to have ready: the queues' and queue-7.txt's.
BINARIES="b2cf078 d87aca8"
log() { echo "$(date -u +%F' '%T) $*" | tee -a "$here/machine.log"; }
cd "$root"
bash .ci/setup
mkdir -p "$bins"
for commit in $BINARIES; do
  bin="$bins/gaitlab-$commit"
  if ! [ -x "$bin" ]; then
    tree="$bins/wt-$commit"
    [ -d "$tree" ] || git worktree add -f "$tree" "$commit" >/dev/null
    (cd "$tree" && cargo build --release -q)
    cp "$tree/target/release/gaitlab" "$bin"
    log "start.sh: rebuilt the frozen binary gaitlab-$commit from its commit ($(rustc --version))"
  fi
done
bash "$here/carry.sh" restore | while read -r line; do log "start.sh: $line"; done
for q in $QUEUES; do
  commit=${q%%:*} file=${q#*:}
  if pgrep -f "queue.sh .*$file" >/dev/null; then
    log "start.sh: $file's queue is already running"
    continue
  fi
  nohup bash "$here/queue.sh" "$bins/gaitlab-$commit" "$here/$file" >"$bins/queue-$file.out" 2>&1 &
  log "start.sh: started $file with gaitlab-$commit: nohup bash docs/results/claims/provenance/queue.sh $bins/gaitlab-$commit docs/results/claims/provenance/$file"
done
