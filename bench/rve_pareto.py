#!/usr/bin/env python3
"""Run time against error for RVE loading settings (docs/benchmarks.md, "Run time against error"), from measured runs.

Reads CSVs of runs of one RVE and one loading (bench/rve_convergence writes these columns;
the files under bench/data/rve_pareto/ hold runs measured in earlier sessions), takes the
reference row (default: the one with the most steps, the slowest and finest), and for every
other row computes |x / x_ref - 1| of strength, modulus and failure strain, and their maximum.
Cost is steps, not wall time: the runs were timed on a shared machine, and for one RVE and one
composition the steps are what a setting costs on any machine. A row is on the Pareto front
when no other row has both fewer (or as many) steps and a smaller (or equal) error, one of them
strictly.

  bench/rve_pareto.py bench/data/rve_pareto/compression_30um.csv --default "3.33e-5 dt 1" \\
      --md out/pareto.md --svg out/pareto.svg [--errors strength,modulus,failure_strain]
  --require-default-on-front: exit 3 unless the default row is on the front (a check that the
  defaults sit where the issue asks; the CSV records what was measured, the exit says whether
  the default passes).

Columns used: label (or strain_per_transit, dt_factor, damping, hold to make one), steps,
strength_MPa, modulus_GPa, failure_strain, complete (a run that did not reach failure is refused).
"""
import argparse
import csv
import math
import os
import sys

QUANTITIES = {"strength": "strength_MPa", "modulus": "modulus_GPa", "failure_strain": "failure_strain"}


def label_of(r):
    """A row without a label (rve_convergence's own output) is named by its settings."""
    name = f"{float(r['strain_per_transit']):g} dt {float(r['dt_factor']):g}"
    if r.get("damping") not in (None, "") and float(r["damping"]) != 0.7:
        name += f" damping {float(r['damping']):g}"
    if r.get("hold") not in (None, "", "0"):
        name = "hold " + name
    return name


def read_rows(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    if not rows:
        sys.exit(f"rve_pareto: {path}: no rows")
    for r in rows:
        if not r.get("label"):
            if "strain_per_transit" not in r or "dt_factor" not in r:
                sys.exit(f"rve_pareto: {path}: no column 'label' (nor strain_per_transit and dt_factor to make one)")
            r["label"] = label_of(r)
        if r.get("complete") == "0":
            sys.exit(f"rve_pareto: {path}: row '{r['label']}' did not reach final failure (complete = 0)")
        for key in ["steps"] + list(QUANTITIES.values()):
            if key not in r:
                sys.exit(f"rve_pareto: {path}: no column '{key}'")
        r["steps"] = int(float(r["steps"]))
        for col in QUANTITIES.values():
            v = float(r[col])
            if not math.isfinite(v) or v <= 0.0:
                sys.exit(f"rve_pareto: {path}: row '{r['label']}': {col} = {r[col]} (need a positive number)")
            r[col] = v
    return rows


def errors_of(rows, ref, quantities):
    for r in rows:
        r["errors"] = {q: abs(r[QUANTITIES[q]] / ref[QUANTITIES[q]] - 1.0) for q in quantities}
        r["max_error"] = max(r["errors"].values())


def pareto_front(rows):
    front = []
    for r in rows:
        dominated = any(o is not r and o["steps"] <= r["steps"] and o["max_error"] <= r["max_error"]
                        and (o["steps"] < r["steps"] or o["max_error"] < r["max_error"]) for o in rows)
        r["on_front"] = not dominated
        if not dominated:
            front.append(r)
    return sorted(front, key=lambda r: r["steps"])


def markdown(rows, ref, quantities, default, title):
    head = ["setting", "steps"] + [f"{q} error" for q in quantities] + ["max error", "Pareto front"]
    out = [f"### {title}", "", f"Reference: {ref['label']} ({ref['steps']:,} steps; strength {ref['strength_MPa']:.2f} MPa, "
           f"modulus {ref['modulus_GPa']:.2f} GPa, failure strain {ref['failure_strain'] * 100:.3f} %).", "",
           "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in sorted(rows, key=lambda r: r["steps"]):
        name = f"**{r['label']} (default)**" if r["label"] == default else r["label"]
        cells = [name, f"{r['steps']:,}"] + [f"{100 * r['errors'][q]:.1f} %" for q in quantities]
        cells += [f"{100 * r['max_error']:.1f} %", "yes" if r["on_front"] else ""]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def svg(rows, default, title, quantities):
    """Max error (log) against steps (log); points numbered, their settings listed at the right."""
    w, h, ml, mt, mb, plot_w, legend_x = 900, 440, 70, 40, 55, 540, 640
    rows = sorted(rows, key=lambda r: r["steps"])
    xs = [math.log10(r["steps"]) for r in rows]
    ys = [math.log10(max(1e-4, r["max_error"]) * 100) for r in rows]  # log10 of the error in %
    x0, x1 = math.floor(min(xs) * 10) / 10, math.ceil(max(xs) * 10) / 10
    y0, y1 = math.floor(min(ys)), math.ceil(max(ys))
    x1, y1 = max(x1, x0 + 0.1), max(y1, y0 + 1)
    px = lambda x: ml + (x - x0) / (x1 - x0) * plot_w
    py = lambda y: h - mb - (y - y0) / (y1 - y0) * (h - mt - mb)
    e = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
         f'<rect width="{w}" height="{h}" fill="white"/>',
         f'<text x="{ml + plot_w / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>',
         f'<line x1="{ml}" y1="{h - mb}" x2="{ml + plot_w}" y2="{h - mb}" stroke="black"/>',
         f'<line x1="{ml}" y1="{mt}" x2="{ml}" y2="{h - mb}" stroke="black"/>',
         f'<text x="{ml + plot_w / 2}" y="{h - 12}" text-anchor="middle">steps to final failure</text>',
         f'<text x="16" y="{h / 2}" text-anchor="middle" transform="rotate(-90 16 {h / 2})">'
         f'max error of {", ".join(quantities)} (%)</text>']
    for k in range(int(math.floor(x0)), int(math.ceil(x1)) + 1):
        for m in (1, 2, 5):
            x = k + math.log10(m)
            if x0 <= x <= x1:
                e.append(f'<line x1="{px(x):.1f}" y1="{h - mb}" x2="{px(x):.1f}" y2="{h - mb + 5}" stroke="black"/>')
                e.append(f'<text x="{px(x):.1f}" y="{h - mb + 18}" text-anchor="middle">{m * 10 ** k:,.0f}</text>')
    for k in range(y0, y1 + 1):
        for m in (1, 2, 5):
            y = k + math.log10(m)
            if y0 <= y <= y1:
                e.append(f'<line x1="{ml - 5}" y1="{py(y):.1f}" x2="{ml}" y2="{py(y):.1f}" stroke="black"/>')
                e.append(f'<text x="{ml - 8}" y="{py(y) + 4:.1f}" text-anchor="end">{m * 10.0 ** k:g}</text>')
    front = [r for r in rows if r["on_front"]]
    pts = " ".join(f"{px(math.log10(r['steps'])):.1f},{py(math.log10(max(1e-4, r['max_error']) * 100)):.1f}" for r in front)
    e.append(f'<polyline points="{pts}" fill="none" stroke="#d55e00" stroke-width="1.5"/>')
    e.append(f'<text x="{legend_x}" y="{mt}" fill="#d55e00">orange: on the Pareto front</text>')
    e.append(f'<text x="{legend_x}" y="{mt + 16}">ringed: the default</text>')
    for n, (r, x, y) in enumerate(zip(rows, xs, ys), start=1):
        cx, cy = px(x), py(y)
        mine = r["label"] == default
        colour = "#d55e00" if r["on_front"] else "#0072b2"
        ring = ' stroke="black" stroke-width="2"' if mine else ""
        e.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="{6 if mine else 4}" fill="{colour}"{ring}/>')
        e.append(f'<text x="{cx + 6:.1f}" y="{cy - 6:.1f}" font-size="10">{n}</text>')
        weight = ' font-weight="bold"' if mine else ""
        e.append(f'<text x="{legend_x}" y="{mt + 40 + 16 * n}" fill="{colour}"{weight}>{n}: {r["label"]} '
                 f'({100 * r["max_error"]:.1f} %)</text>')
    e.append("</svg>")
    return "\n".join(e) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+", help="one or more CSVs of runs of the same RVE and loading")
    ap.add_argument("--reference", help="label of the reference row (default: the row with the most steps)")
    ap.add_argument("--default", required=True, help="label of the defaults' row")
    ap.add_argument("--errors", default="strength,modulus,failure_strain",
                    help="quantities whose largest error is the error axis")
    ap.add_argument("--title", default="run time against error")
    ap.add_argument("--md")
    ap.add_argument("--svg")
    ap.add_argument("--require-default-on-front", action="store_true")
    a = ap.parse_args()
    quantities = [q.strip() for q in a.errors.split(",") if q.strip()]
    for q in quantities:
        if q not in QUANTITIES:
            sys.exit(f"rve_pareto: --errors: unknown quantity '{q}' (known: {', '.join(QUANTITIES)})")
    rows = [r for path in a.csv for r in read_rows(path)]
    labels = [r["label"] for r in rows]
    if len(set(labels)) != len(labels):
        sys.exit(f"rve_pareto: two rows share a label: {sorted(l for l in labels if labels.count(l) > 1)}")
    ref = (max(rows, key=lambda r: r["steps"]) if a.reference is None
           else next((r for r in rows if r["label"] == a.reference), None))
    if ref is None:
        sys.exit(f"rve_pareto: --reference '{a.reference}' is not a row (rows: {labels})")
    if a.default not in labels:
        sys.exit(f"rve_pareto: --default '{a.default}' is not a row (rows: {labels})")
    if a.default == ref["label"]:
        sys.exit("rve_pareto: the default is the reference: nothing to compare")
    others = [r for r in rows if r is not ref]
    errors_of(others, ref, quantities)
    pareto_front(others)
    text = markdown(others, ref, quantities, a.default, a.title)
    if a.md:
        os.makedirs(os.path.dirname(os.path.abspath(a.md)), exist_ok=True)  # run alone (ctest -R) too
        with open(a.md, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    if a.svg:
        with open(a.svg, "w") as f:
            f.write(svg(others, a.default, a.title, quantities))
    d = next(r for r in others if r["label"] == a.default)
    print(f"rve_pareto: default '{a.default}': {d['steps']:,} steps, max error {100 * d['max_error']:.2f} % "
          f"({'on' if d['on_front'] else 'NOT on'} the front)", file=sys.stderr)
    if a.require_default_on_front and not d["on_front"]:
        sys.exit(3)


if __name__ == "__main__":
    main()
