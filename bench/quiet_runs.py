#!/usr/bin/env python3
"""Time the standard scene on a shared, noisy machine.

Cycles through configurations (bare kernel, throughput reduced/full at 1 and 2 threads),
starting each run only when the machine looks idle, and records for every run how much
CPU everything else used while it ran ("other load", in cores: system-wide busy time from
/proc/stat minus the run's own CPU time, over its wall time). Summaries can then keep only
the runs that had the machine to themselves.

  bench/quiet_runs.py --build build-bench --minutes 30 --out runs.jsonl
  bench/quiet_runs.py --summary runs.jsonl [--max-other 0.25]

Each record: {"config", "other_load", "idle_wait_s", "wall_s", "run": <the program's --json>}.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

CONFIGS = ["bare", "reduced:1", "reduced:2", "full:1", "full:2"]


def cpu_times():
    """(busy, total) jiffies over all CPUs from /proc/stat."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + v[4]  # idle + iowait
    total = sum(v[:8])
    return total - idle, total


def busy_cores(seconds):
    b0, t0 = cpu_times()
    time.sleep(seconds)
    b1, t1 = cpu_times()
    ncpu = os.cpu_count() or 1
    return ncpu * (b1 - b0) / max(1, t1 - t0)


def command(build, cfg, steps):
    """`bare` | `COMPOSITION:THREADS` (programs of --build), or `PROGRAM:bare` |
    `PROGRAM:COMPOSITION:THREADS` for a bare_kernel or throughput program elsewhere
    (another build folder, an experimental engine)."""
    b = os.path.join(build, "bench")
    parts = cfg.split(":")
    if parts[-1] == "bare":
        prog = parts[0] if len(parts) == 2 else os.path.join(b, "bare_kernel")
        return [prog, "--steps", str(steps), "--json"]
    prog = parts[0] if len(parts) == 3 else os.path.join(b, "throughput")
    comp, threads = parts[-2:]
    return [prog, "--composition", comp, "--threads", threads, "--steps", str(steps), "--json"]


def threads_of(cfg):
    return 1 if cfg.split(":")[-1] == "bare" else int(cfg.split(":")[-1])


def timed(cmd):
    hz = os.sysconf("SC_CLK_TCK")
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    b0, _ = cpu_times()
    w0 = time.monotonic()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    wall = time.monotonic() - w0
    b1, _ = cpu_times()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    own = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)  # core-seconds of the run itself
    busy = (b1 - b0) / hz  # core-seconds of everything
    return json.loads(out), wall, max(0.0, busy - own) / wall


def collect(args):
    deadline = time.monotonic() + 60 * args.minutes
    k = 0
    with open(args.out, "a") as out:
        while time.monotonic() < deadline:
            # The next configuration, in turn, whose cores are idle now: others may use the
            # cores a run leaves free. Runs that need more wait for their turn to come round.
            w0 = time.monotonic()
            cfg = None
            while cfg is None and time.monotonic() < deadline:
                busy = busy_cores(1.0)
                for d in range(len(args.configs)):
                    c = args.configs[(k + d) % len(args.configs)]
                    if busy <= max(0, (os.cpu_count() or 1) - threads_of(c)) + args.idle:
                        cfg, k = c, k + d
                        break
            if cfg is None:
                break
            threads = threads_of(cfg)
            run, wall, other = timed(command(args.build, cfg, args.steps))
            rec = {"config": cfg, "threads": threads, "other_load": round(other, 3), "idle_wait_s": round(time.monotonic() - w0 - wall, 1),
                   "wall_s": round(wall, 3), "loadavg": open("/proc/loadavg").read().split()[0], "run": run}
            out.write(json.dumps(rec) + "\n")
            out.flush()
            print(f"{cfg:10s} {run['particle_steps_per_s'] / 1e6:7.2f} M p-s/s   other load {other:.2f} cores", flush=True)
            k += 1


def label(cfg):
    """Short name: `reduced:1`, or `BUILD:reduced:1` for a program of another build folder."""
    parts = cfg.split(":")
    if len(parts) == 1 or (len(parts) == 2 and parts[-1] != "bare"):
        return cfg
    d = os.path.dirname(parts[0])
    if os.path.basename(d) == "bench":
        d = os.path.dirname(d)
    return os.path.basename(d) + ":" + ":".join(parts[1:])


def summary(args):
    recs = [json.loads(l) for l in open(args.summary) if l.strip()]
    ncpu = os.cpu_count() or 1
    free = args.spare_cores
    print(f"runs kept: other load during the run <= {args.max_other} cores"
          + (f" beyond the {ncpu} - threads cores the run leaves free" if free else ""))

    def keep(r):
        return r["other_load"] <= args.max_other + (max(0, ncpu - threads_of(r["config"])) if free else 0)

    print(f"{'config':<34}{'median M p-s/s':>15}{'best':>8}{'M bond-s/s':>12}{'kept/all':>10}  other load (kept)")
    med = {}
    for cfg in dict.fromkeys(r["config"] for r in recs):
        rs = [r for r in recs if r["config"] == cfg]
        kept = [r for r in rs if keep(r)]
        if not kept:
            continue
        rates = [r["run"]["particle_steps_per_s"] for r in kept]
        bonds = [r["run"]["bond_steps_per_s"] for r in kept]
        loads = [r["other_load"] for r in kept]
        name = label(cfg)
        med[name] = statistics.median(rates)
        print(f"{name:<34}{med[name] / 1e6:15.2f}{max(rates) / 1e6:8.2f}{statistics.median(bonds) / 1e6:12.2f}"
              f"{len(kept):>5}/{len(rs):<4}  {min(loads):.2f} - {max(loads):.2f}")
    print("ratios of medians:")
    builds = dict.fromkeys(n.rsplit(":", 2)[0] + ":" if n.count(":") >= 2 or (n.count(":") == 1 and n.endswith(":bare")) else "" for n in med)
    for b in builds:
        pre = b if b else ""
        bare = (b + "bare") if b else "bare"
        for x, y in [("reduced:2", "reduced:1"), ("full:2", "full:1"), ("full:1", "reduced:1"), ("full:2", "reduced:2"),
                     ("reduced:1", None), ("full:1", None)]:
            a, c = pre + x, (pre + y) if y else bare
            if a in med and c in med:
                print(f"  {a:>30} / {c:<30} = {med[a] / med[c]:.3f}")
    for n in med:  # another build against the default one, configuration by configuration
        base = n.split(":", 1)[1] if n.count(":") >= 2 or n.endswith(":bare") and n != "bare" else None
        if base and base in med:
            print(f"  {n:>30} / {base:<30} = {med[n] / med[base]:.3f}")
    # Engine over bare from neighbouring runs (the same minute), per build folder.
    for b in builds:
        bare_cfg = [i for i, r in enumerate(recs) if label(r["config"]) == (b + "bare" if b else "bare") and keep(r)]
        for x in ("reduced:1", "full:1"):
            rr = []
            for i, r in enumerate(recs):
                if label(r["config"]) == b + x and keep(r) and bare_cfg:
                    j = min(bare_cfg, key=lambda j: abs(j - i))
                    rr.append(r["run"]["particle_steps_per_s"] / recs[j]["run"]["particle_steps_per_s"])
            if rr:
                print(f"  {b + x:>30} / nearest bare run: median {statistics.median(rr):.3f}"
                      f" [{min(rr):.3f}, {max(rr):.3f}] over {len(rr)} pairs")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build-bench")
    p.add_argument("--minutes", type=float, default=20.0)
    p.add_argument("--steps", type=int, default=10000)
    p.add_argument("--idle", type=float, default=0.15,
                   help="start a run when others use <= this many cores beyond those the run leaves free")
    p.add_argument("--out", default="quiet_runs.jsonl")
    p.add_argument("--configs", nargs="+", default=CONFIGS,
                   help="bare | COMPOSITION:THREADS | PROGRAM:COMPOSITION:THREADS (default: %(default)s)")
    p.add_argument("--summary", help="summarise a JSONL file instead of collecting")
    p.add_argument("--max-other", type=float, default=0.25, help="summary: keep runs with others below this")
    p.add_argument("--spare-cores", action="store_true",
                   help="summary: also allow others on the cores a run does not use (1-thread runs on 2 cores)")
    args = p.parse_args()
    if args.summary:
        summary(args)
    else:
        collect(args)


if __name__ == "__main__":
    sys.exit(main())
