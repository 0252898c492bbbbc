#!/usr/bin/env bash
# Measure the standard scene the way docs/benchmarks.md reports it: ROUNDS interleaved
# rounds of {bare kernel, reduced 1/2 threads, full 1/2 threads}, one timed run of
# STEPS steps each per round, so that a change of machine load hits every configuration
# alike; then the median and min per configuration, the ratios, and the load seen.
#
#   bench/run_benchmarks.sh [BUILD_DIR] [ROUNDS] [STEPS]     (defaults: build-bench 5 10000)
#
# Output: a JSON line per run in $OUT (default BUILD_DIR/bench/results.jsonl) and a summary.
set -euo pipefail
build=${1:-build-bench}
rounds=${2:-5}
steps=${3:-10000}
bin="$build/bench"
out=${OUT:-$bin/results.jsonl}
: >"$out"
load() { cut -d' ' -f1 /proc/loadavg; }
for ((r = 1; r <= rounds; r++)); do
  for cfg in bare reduced:1 reduced:2 full:1 full:2; do
    l0=$(load)
    if [[ $cfg == bare ]]; then
      line=$("$bin/bare_kernel" --steps "$steps" --json)
    else
      line=$("$bin/throughput" --composition "${cfg%%:*}" --threads "${cfg##*:}" --steps "$steps" --json)
    fi
    echo "{\"round\": $r, \"config\": \"$cfg\", \"load_before\": $l0, \"load_after\": $(load), \"run\": $line}" >>"$out"
    echo "round $r $cfg: $(grep -o '"particle_steps_per_s": [0-9.e+]*' <<<"$line") (load $l0)"
  done
done
python3 - "$out" <<'EOF'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
by = {}
for r in runs:
    by.setdefault(r["config"], []).append(r)
med = {}
print(f"\n{'config':<12}{'median M p-s/s':>16}{'min time (best) M':>20}{'M bond-s/s':>12}{'runs':>6}  load (1-min avg) range")
for cfg, rs in by.items():
    rates = [x["run"]["particle_steps_per_s"] for x in rs]
    bonds = [x["run"]["bond_steps_per_s"] for x in rs]
    loads = [x["load_before"] for x in rs] + [x["load_after"] for x in rs]
    med[cfg] = statistics.median(rates)
    print(f"{cfg:<12}{med[cfg]/1e6:16.2f}{max(rates)/1e6:20.2f}{statistics.median(bonds)/1e6:12.2f}{len(rs):6d}  {min(loads):.2f} - {max(loads):.2f}")
def ratio(a, b):
    if a in med and b in med:
        print(f"  {a} / {b} = {med[a] / med[b]:.3f}")
print("\nratios of medians:")
ratio("reduced:2", "reduced:1"); ratio("full:2", "full:1")
ratio("full:1", "reduced:1"); ratio("full:2", "reduced:2")
ratio("reduced:1", "bare"); ratio("full:1", "bare")
# Per-round ratios (same minute): engine reduced 1 thread over bare.
pairs = {}
for r in runs:
    pairs.setdefault(r["round"], {})[r["config"]] = r["run"]["particle_steps_per_s"]
rr = [p["reduced:1"] / p["bare"] for p in pairs.values() if "bare" in p and "reduced:1" in p]
if rr:
    print(f"  reduced:1 / bare per round: median {statistics.median(rr):.3f}, range {min(rr):.3f} - {max(rr):.3f}")
EOF
