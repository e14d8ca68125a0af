#!/usr/bin/env bash
# Carries unfinished jobs across a machine that does not keep results/
# between sessions (every session of issue 26 so far began on a fresh
# machine). `save` packs each unfinished job directory under results/ (a
# checkpoint, no final.json) into inflight/ beside this script, to be
# committed; `restore` unpacks them back under results/, where the queue's
# next run resumes each from its checkpoint (exactly: rows written after
# the checkpoint are dropped on resume, as after a kill -9). Jobs over
# MAX_MB (SAC's replay buffer) are not carried, and say so. The running
# jobs are paused while they are packed, so that no checkpoint is half
# written.
#
#   bash docs/results/claims/provenance/carry.sh save|restore
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root="$here/../../../.."
inflight="$here/inflight"
max_mb=${MAX_MB:-40}
cd "$root"
case "${1:-}" in
  save)
    mkdir -p "$inflight"
    rm -f "$inflight"/*.tar.gz
    running=$(pgrep -f '/gaitlab-[0-9a-f]+ experiment ' | tr '\n' ' ' || true)
    [ -n "$running" ] && kill -STOP $running
    trap '[ -n "$running" ] && kill -CONT $running' EXIT
    for ck in results/*/*/seed*/checkpoint; do
      [ -d "$ck" ] || continue
      job=$(dirname "$ck")
      [ -f "$job/final.json" ] && continue
      mb=$(du -sm "$job" | cut -f1)
      name=$(echo "${job#results/}" | tr '/' '+')
      if [ "$mb" -gt "$max_mb" ]; then
        echo "carry: $job is $mb MB (over $max_mb): not carried"
        continue
      fi
      tar -czf "$inflight/$name.tar.gz" -C results "${job#results/}"
      echo "carry: saved $job ($mb MB) as inflight/$name.tar.gz"
    done
    ;;
  restore)
    for t in "$inflight"/*.tar.gz; do
      [ -f "$t" ] || continue
      job="results/$(basename "$t" .tar.gz | tr '+' '/')"
      if [ -d "$job" ]; then
        echo "carry: $job exists: left as it is"
        continue
      fi
      mkdir -p results
      tar -xzf "$t" -C results
      echo "carry: restored $job"
    done
    ;;
  *)
    echo "usage: carry.sh save|restore" >&2
    exit 2
    ;;
esac
