#!/bin/bash
# Where a learner's time goes, one thread: perf profiles of
#   1. SAC's update alone (gaitlab bench learners --this-process --only sac:
#      batch 256, 256 x 256, 200 updates a round),
#   2. PPO's update alone (--only ppo512: 10 epochs of a 2048 batch in
#      minibatches of 512, one update a round),
#   3. PPO end to end with SB3's settings (gaitlab bench train --this-process),
# summed into groups (matrix kernel, packing, copies, libm, Bullet, the rest)
# and written to docs/bench/profile.md. Needs perf (linux-perf); run it on
# a quiet machine from the repository's root: bash docs/bench/profile.sh
set -euo pipefail
cargo build --release
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export RAYON_NUM_THREADS=1
run() { # name, command...
  local name=$1; shift
  perf record -q -F 999 -o "$tmp/$name.data" "$@" > "$tmp/$name.out" 2>/dev/null
  perf report -i "$tmp/$name.data" --no-children --sort dso,symbol --stdio 2>/dev/null \
    | grep -E '^ +[0-9.]+%' > "$tmp/$name.txt"
}
run sac target/release/gaitlab bench learners --this-process --only sac --repeats 8
run ppo target/release/gaitlab bench learners --this-process --only ppo512 --repeats 12
run ppo_end_to_end target/release/gaitlab bench train --this-process --ppo-steps 16384 --sac-steps 2
python3 - "$tmp" "$(lscpu | sed -n 's/^Model name: *//p')" "$(git rev-parse --short HEAD)" > docs/bench/profile.md <<'PY'
import re, sys
tmp, cpu, commit = sys.argv[1:]
groups = [
    ("matrix kernel (matrixmultiply's microkernel)", lambda d, s: "sgemm_kernel" in s or "masked_kernel" in s),
    ("packing of the product's operands", lambda d, s: "packing::" in s),
    ("memmove and memset (copies, zeroing)", lambda d, s: re.search(r"__mem(move|set|cpy)", s)),
    ("libm (exp, log, tanh, cos: the bits of every result)", lambda d, s: d.startswith("libm")),
    ("Bullet (libBullet*)", lambda d, s: "Bullet" in d),
    ("the rest", lambda d, s: True),
]
titles = {
    "sac": "SAC update alone, batch 256 (`gaitlab bench learners --this-process --only sac --repeats 8`)",
    "ppo": "PPO update alone, minibatch 512 (`gaitlab bench learners --this-process --only ppo512 --repeats 12`)",
    "ppo_end_to_end": "PPO end to end, SB3's settings (`gaitlab bench train --this-process --ppo-steps 16384 --sac-steps 2`)",
}
print("# Where the learners' time goes: perf profiles, one thread\n")
print(f"Written by `bash docs/bench/profile.sh` at commit {commit}, {cpu}. Share of the process's "
      "samples (perf record at 999 Hz), summed by group; the top symbols follow each table.\n")
for name, title in titles.items():
    rows = []
    for line in open(f"{tmp}/{name}.txt"):
        m = re.match(r"\s*([0-9.]+)%\s+(\S+)\s+\[[.k]\]\s+(.*?)\s+-\s+-\s*$", line) or \
            re.match(r"\s*([0-9.]+)%\s+(\S+)\s+\[[.k]\]\s+(.*)$", line)
        if m:
            rows.append((float(m.group(1)), m.group(2), m.group(3).strip()))
    sums = {g: 0.0 for g, _ in groups}
    for pct, dso, sym in rows:
        for g, test in groups:
            if test(dso, sym):
                sums[g] += pct
                break
    learner = name.split("_")[0]
    out = [l for l in open(f"{tmp}/{name}.out").read().splitlines() if learner in l]
    print(f"## {title}\n")
    if out:
        print(f"Its own report: `{out[-1]}`\n")
    print("| group | share of samples |\n|---|---:|")
    for g, _ in groups:
        print(f"| {g} | {sums[g]:.1f} % |")
    print("\nTop symbols:\n")
    print("| share | object | symbol |\n|---:|---|---|")
    for pct, dso, sym in rows[:12]:
        print(f"| {pct:.2f} % | {dso} | `{sym[:90]}` |")
    print()
PY
echo "wrote docs/bench/profile.md"
