#!/usr/bin/env python3
"""The rows of a bench/rve_pareto.py CSV from finished transverse_compression or
transverse_shear run folders (their summary.json), so the data files are made from the runs,
not typed in.

  bench/pareto_rows.py docs/results/gap0.05_63um/compression_rve1 RUN... > rows.csv

Each folder must hold a complete run (summary.json with "complete": true) of the same test,
size and seed, on the same calibration (gap, matrix bond strength, fibre bond modulus); the
rows come out in the order given, labelled "<strain_per_transit> dt <dt_factor>" (1.11e-5 dt
0.8). Exit 2 with the folder named where one is missing, unreadable, incomplete, different or
holds a value that is not a positive finite number.

  --check CSV: compare instead of print: exit 1, naming the first row that differs, unless the
  CSV's rows (its # comment lines aside) are exactly these (a data file that drifted from its runs).
"""
import argparse
import json
import math
import os
import re
import sys

COLUMNS = ["label", "strain_per_transit", "dt_factor", "hold", "steps", "strength_MPa", "strain_at_peak",
           "failure_strain", "modulus_GPa", "max_mass_factor"]


def fail(msg):
    sys.stderr.write(f"pareto_rows: {msg}\n")
    sys.exit(2)


def short(x):
    """1.11e-05 -> 1.11e-5, the way the data files name rates."""
    return re.sub(r"e([+-])0*(\d)", r"e\1\2", f"{x:g}").replace("e+", "e")


def row_of(run):
    path = os.path.join(run, "summary.json")
    if not os.path.isfile(path):
        fail(f"{run}: no summary.json")
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: not readable as JSON ({e})")
    if s.get("complete") is not True:
        fail(f"{run}: the run did not reach final failure (complete = {s.get('complete')})")
    test = s.get("test")
    modulus = s.get("E_Pa") if test == "compression" else s.get("G_Pa")
    if modulus is None:
        fail(f"{run}: no modulus ({'E_Pa' if test == 'compression' else 'G_Pa'}) in summary.json")
    for k in ("strain_per_transit", "dt_factor", "steps", "strength_Pa", "strain_at_peak", "failure_strain"):
        v = s.get(k)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v <= 0:
            fail(f"{path}: '{k}' = {v!r} (need a positive finite number)")
    if not (isinstance(modulus, (int, float)) and math.isfinite(modulus) and modulus > 0):
        fail(f"{path}: modulus = {modulus!r} (need a positive finite number)")
    rate, dt = float(s["strain_per_transit"]), float(s["dt_factor"])
    key = (test, s.get("size_um"), s.get("seed"), s.get("bond_gap_ratio"),
           s.get("matrix_bond_strength_Pa"), s.get("fibre_bond_modulus_Pa"))
    return key, {
        "label": f"{short(rate)} dt {dt:g}",
        "strain_per_transit": short(rate),
        "dt_factor": f"{dt:g}",
        "hold": "1" if s.get("hold") else "0",
        "steps": str(int(s["steps"])),
        "strength_MPa": f"{s['strength_Pa'] / 1e6:.4f}",
        "strain_at_peak": f"{s['strain_at_peak']:.5f}",
        "failure_strain": f"{s['failure_strain']:.5f}",
        "modulus_GPa": f"{modulus / 1e9:.4f}",
        "max_mass_factor": f"{s.get('max_mass_factor', 1):g}",
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="run folders, each with a summary.json")
    ap.add_argument("--check", metavar="CSV", help="compare with this data file instead of printing")
    args = ap.parse_args()
    rows, first = [], None
    for run in args.runs:
        key, row = row_of(run)
        if first is None:
            first = (run, key)
        elif key != first[1]:
            fail(f"{run}: another test, RVE or calibration than {first[0]} ({key} against {first[1]})")
        rows.append(row)
    labels = [r["label"] for r in rows]
    if len(set(labels)) != len(labels):
        fail(f"two runs with the same settings: {labels}")
    lines = [",".join(COLUMNS)] + [",".join(r[c] for c in COLUMNS) for r in rows]
    if args.check is None:
        print("\n".join(lines))
        return
    try:
        with open(args.check) as f:
            data = [line.rstrip("\n") for line in f if not line.startswith("#") and line.strip()]
    except OSError as e:
        fail(f"--check {args.check}: {e.strerror}")
    for k in range(max(len(lines), len(data))):
        want = lines[k] if k < len(lines) else "(no row)"
        got = data[k] if k < len(data) else "(no row)"
        if want != got:
            sys.stderr.write(f"pareto_rows: {args.check}: line {k + 1} of the rows is\n  {got}\nbut the runs give\n  {want}\n")
            sys.exit(1)
    print(f"pareto_rows: {args.check}: {len(rows)} rows, as the runs give")


if __name__ == "__main__":
    main()
