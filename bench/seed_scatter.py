#!/usr/bin/env python3
"""Seed-to-seed scatter of a calibrated material's elastic constants (data/parameters/README.md).

Reads the summary.json of `calibrate --check-parameters P --size-um S --seed K [--gap-ratio G]`
runs (one folder a run; a summary without gap_ratio is from before the flag: 0.01), groups them
by size and bond gap ratio, and prints per group: the mean, the sample standard deviation and
the spread (max - min) / mean of E and nu, and the same for the nu of the isotropic projection
of the measured stiffness (bulk K = (C11 + C22 + 2 C12) / 4, shear mu = (C11 + C22 - 2 C12) / 8
+ C66 / 2, nu = (K - mu) / (K + mu)), which counts C66 and is blind to which axis is stiffer; then
the share of the sets of three seeds whose nu spreads by 1 % or less; the correlation of nu with
the packing's anisotropy (C22 - C11) / C, its coordination number and its wall stress before
sigma_0. `--csv F` writes one row a run.

  bench/seed_scatter.py out/fibre40_s* out/fibre80_s* [--csv runs.csv] [--md table.md]
"""
import argparse
import itertools
import json
import math
import os
import statistics
import sys


def load(folder):
    path = os.path.join(folder, "summary.json")
    if not os.path.isfile(path):
        sys.exit(f"seed_scatter: {folder}: no summary.json (not a run folder, or the run has not finished)")
    with open(path) as f:
        s = json.load(f)
    if s.get("complete") is not True:
        sys.exit(f"seed_scatter: {folder}: not a complete run")
    c11, c22, c12, c66 = (s[k] for k in ("C11_Pa", "C22_Pa", "C12_Pa", "C66_Pa"))
    k = (c11 + c22 + 2 * c12) / 4
    mu = (c11 + c22 - 2 * c12) / 8 + c66 / 2
    c = (c11 + c22) / 2
    return {"folder": folder, "size_um": s["size_um"], "gap_ratio": s.get("gap_ratio", 0.01), "seed": s["seed"], "E_GPa": s["E_Pa"] * 1e-9, "nu": s["nu"],
            "nu_projected": (k - mu) / (k + mu), "anisotropy": (c22 - c11) / c,
            "coordination": s.get("coordination", math.nan), "rattlers": s.get("rattlers", math.nan),
            "wall_stress_before_MPa": s["wall_stress_before_Pa"] * 1e-6, "particles": s["particles"]}


def stats(xs):
    m = statistics.fmean(xs)
    sd = statistics.stdev(xs) if len(xs) > 1 else math.nan
    return m, sd / m, (max(xs) - min(xs)) / m


def triples_within(xs, tolerance=0.01):
    """Share of the sets of three seeds whose spread is within tolerance (the issue's test)."""
    t = list(itertools.combinations(xs, 3))
    return sum((max(c) - min(c)) / statistics.fmean(c) <= tolerance for c in t) / len(t) if t else math.nan


def corr(xs, ys):
    if len(xs) < 3 or any(math.isnan(v) for v in xs + ys):
        return math.nan
    return statistics.correlation(xs, ys)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+")
    ap.add_argument("--csv")
    ap.add_argument("--md")
    a = ap.parse_args()
    runs = [load(f) for f in a.folders]
    groups = sorted({(r["size_um"], r["gap_ratio"]) for r in runs})
    lines = ["| size | bond gap ratio | seeds | particles | E mean (GPa), sd, spread | nu mean, sd, spread | projected nu mean, sd, spread "
             "| 3-seed sets within 1 %: nu, projected nu | corr(nu, anisotropy) | corr(nu, coordination) "
             "| corr(nu, wall stress) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for size, gap in groups:
        g = sorted((r for r in runs if (r["size_um"], r["gap_ratio"]) == (size, gap)), key=lambda r: r["seed"])
        nu = [r["nu"] for r in g]
        e, n, p = stats([r["E_GPa"] for r in g]), stats(nu), stats([r["nu_projected"] for r in g])
        lines.append(
            f"| {size:g} um | {gap:g} | {len(g)} | {round(statistics.fmean(r['particles'] for r in g)):,} "
            f"| {e[0]:.2f}, {100 * e[1]:.1f} %, {100 * e[2]:.1f} % | {n[0]:.4f}, {100 * n[1]:.1f} %, {100 * n[2]:.1f} % "
            f"| {p[0]:.4f}, {100 * p[1]:.1f} %, {100 * p[2]:.1f} % "
            f"| {100 * triples_within(nu):.0f} %, {100 * triples_within([r['nu_projected'] for r in g]):.0f} % "
            f"| {corr(nu, [abs(r['anisotropy']) for r in g]):+.2f} | {corr(nu, [r['coordination'] for r in g]):+.2f} "
            f"| {corr(nu, [r['wall_stress_before_MPa'] for r in g]):+.2f} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)
    if a.csv:
        keys = list(runs[0].keys())
        with open(a.csv, "w") as f:
            f.write(",".join(keys) + "\n")
            for r in sorted(runs, key=lambda r: (r["size_um"], r["gap_ratio"], r["seed"])):
                f.write(",".join(f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k]) for k in keys) + "\n")


if __name__ == "__main__":
    main()
