#!/usr/bin/env python3
"""The readings table of docs/fidelity.md from rve_choices CSV files.

One row per (file label, variant): C1 (Y_T), C2 (S_T) and C3 (Y_C) strengths in MPa, a stiffness from
the C1 curve (secant to 3 MPa, inside every reading's elastic range, when the file has curves), damage at the peak
(complete debonds / interface yields / matrix cracks) and the C3 crack band's angle.

    fidelity_table.py LABEL=FILE.csv[:CURVES_DIR] ... [--md OUT.md]

A value that is missing in every file is shown as a dash; a run that did not reach final
failure (complete 0) is marked "cap" (its strength is the largest stress up to the strain cap).
"""
import csv
import math
import os
import sys


def secant_modulus(path, level=3e6):
    """E from a C1 record table: sigma22 / normal strain where sigma22 first rises by `level` (Pa)."""
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if not r["step"].startswith("#")]
    except (OSError, KeyError):
        return None
    s = [float(r["sigma22_Pa"]) for r in rows]
    e = [float(r["edge_normal_strain"]) for r in rows]
    if not s:
        return None
    s0, e0 = s[0], e[0]
    for si, ei in zip(s, e):
        if si - s0 >= level and ei > e0:
            return (si - s0) / (ei - e0)
    return None


def main(argv):
    md = None
    if "--md" in argv:
        i = argv.index("--md")
        md = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    table = {}  # (label, variant) -> case -> row
    order = []
    curves_of = {}
    for spec in argv:
        if "=" not in spec:
            print(f"fidelity_table: '{spec}' is not LABEL=FILE.csv[:CURVES]", file=sys.stderr)
            return 2
        label, rest = spec.split("=", 1)
        path, _, curves = rest.partition(":")
        try:
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
        except OSError as e:
            print(f"fidelity_table: {path}: {e.strerror}", file=sys.stderr)
            return 2
        for r in rows:
            key = (label, r["variant"])
            if key not in table:
                table[key] = {}
                order.append(key)
                curves_of[key] = curves
            table[key][r["case"]] = r
    out = ["| reading | Y_T = C1 | S_T = C2 | Y_C = C3 | C1 secant to 3 MPa (not the probe E2) | at C3's peak: debonds / yields / matrix cracks | C3 band |",
           "|---|---|---|---|---|---|---|"]

    def strength(c):
        if c is None:
            return "-"
        v = float(c["strength_MPa"])
        return f"{v:.2f}" + ("" if c["complete"] == "1" else " (cap)")

    for key in order:
        cases = table[key]
        c3 = cases.get("C3")
        e2 = "-"
        if key in curves_of and curves_of[key]:
            e = secant_modulus(os.path.join(curves_of[key], f"{key[1]}_C1.csv"))
            if e is not None and math.isfinite(e):
                e2 = f"{e * 1e-9:.1f} GPa"
        dmg = f"{c3['debonds_peak']} / {c3['interface_yields_peak']} / {c3['matrix_cracks_peak']}" if c3 else "-"
        band = f"{float(c3['band_deg']):.0f} deg" if c3 and "band_deg" in c3 and c3["band_deg"] not in ("", "nan") else "-"
        out.append(f"| {key[0]} {key[1]} | {strength(cases.get('C1'))} | {strength(cases.get('C2'))} | "
                   f"{strength(c3)} | {e2} | {dmg} | {band} |")
    text = "\n".join(out) + "\n"
    if md:
        os.makedirs(os.path.dirname(md) or ".", exist_ok=True)
        with open(md, "w") as f:
            f.write(text)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
