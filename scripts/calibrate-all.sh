#!/usr/bin/env bash
# Regenerates the shipped calibration, data/parameters/ (read by specimen::rve_materials_from):
#   matrix: 63 um sample (the paper's), seed 1: E, nu on the small-strain tangent, Y_mc 120 MPa;
#   fibre:  40 um samples, E and nu on the mean of seeds 1-3 (one seed's nu is its sample's
#           anisotropy: data/parameters/README.md); then the parameters probed on seeds 2 and 3
#           (they reproduce the calibration's per-seed values).
# Each calibrate run must end complete (targets met) or this script stops. The folder is then a
# run folder of its own: summary.json says complete and names the runs it was assembled from.
# The samples are bonded at GAP (bond gap ratio, default 0.05: the pairs the sigma_0 shrink opens
# stay bonded, data/parameters/README.md; recorded in each parameters.json, and RVEs built from the
# folder are bonded alike) and numbered in placement order (--creation-order), as the first
# shipped files were made before the space-filling-curve order existed.
#   scripts/calibrate-all.sh                 (BUILD=build THREADS=2 OUT=out/calibrate-all)
#   ASSEMBLE_ONLY=1 scripts/calibrate-all.sh (the runs exist under OUT: only copy them)
#   GAP=0.01 FIBRE_ALPHA_BRACKET="1.15 1.3" DEST=data/parameters/gap0.01 OUT=out/calibrate-gap0.01 \
#     scripts/calibrate-all.sh               (the set shipped as default until session 18)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
out=${OUT:-$root/out/calibrate-all}
threads=${THREADS:-2}
gap=${GAP:-0.05}
read -r -a bracket <<< "${FIBRE_ALPHA_BRACKET:-2 4}"
dest=${DEST:-$root/data/parameters}
cal=$build/examples/calibrate
[ -x "$cal" ] || { echo "calibrate-all: $cal not built (ninja -C $build calibrate)" >&2; exit 1; }

if [ "${ASSEMBLE_ONLY:-0}" != 1 ]; then
  # The first strength run at Y_mc / 1.23, as when both shipped matrices were made: calibrate's own
  # first guess follows the gap since session 20 (1.60 at 0.05 r) and lands in one run on another
  # bond strength within the 2 % tolerance (75.0 MPa for 121.3 against the shipped 73.85 for 118.2).
  "$cal" --material matrix --size-um 63 --seed 1 --gap-ratio "$gap" --creation-order --threads "$threads" \
         --expected-strength-ratio "${MATRIX_STRENGTH_RATIO:-1.23}" --out "$out/matrix"
  "$cal" --material fibre --size-um 40 --seed 1 --samples 3 --alpha-bracket "${bracket[@]}" --gap-ratio "$gap" \
         --creation-order --threads "$threads" --out "$out/fibre"
  for seed in 2 3; do  # the gap is the file's
    "$cal" --material fibre --size-um 40 --seed "$seed" --creation-order --threads "$threads" \
           --check-parameters "$out/fibre/parameters.json" --out "$out/fibre_check_seed$seed"
  done
fi

for run in matrix fibre fibre_check_seed2 fibre_check_seed3; do
  grep -q '"complete": true' "$out/$run/summary.json" || { echo "calibrate-all: $out/$run is not complete" >&2; exit 1; }
done
# The folder's gap is the one its runs recorded, not the environment's (ASSEMBLE_ONLY may be
# given another GAP than the runs were made with); both phases must agree.
gap_of() { sed -n 's/.*"bond_gap_ratio": *\([0-9.eE+-]*\).*/\1/p' "$1"; }
gap=$(gap_of "$out/matrix/parameters.json")
fibre_gap=$(gap_of "$out/fibre/parameters.json")
[ -n "$gap" ] || { echo "calibrate-all: $out/matrix/parameters.json records no bond_gap_ratio" >&2; exit 1; }
[ "$gap" = "$fibre_gap" ] || { echo "calibrate-all: matrix bonded at gap $gap, fibre at '$fibre_gap'" >&2; exit 1; }
mkdir -p "$dest"
cp "$out/matrix/parameters.json" "$dest/matrix.json"
cp "$out/matrix/summary.json" "$dest/matrix.summary.json"
cp "$out/matrix/table3.md" "$dest/matrix.table3.md"
cp "$out/fibre/parameters.json" "$dest/fibre.json"
cp "$out/fibre/summary.json" "$dest/fibre.summary.json"
cp "$out/fibre/table3.md" "$dest/fibre.table3.md"
for seed in 2 3; do cp "$out/fibre_check_seed$seed/summary.json" "$dest/fibre.check_seed$seed.summary.json"; done
cat > "$dest/summary.json" <<JSON
{
  "made_by": "scripts/calibrate-all.sh",
  "bond_gap_ratio": $gap,
  "made_at": "$(date -u +%Y-%m-%dT%H:%M:%SZ)",
  "matrix_run": "matrix.summary.json",
  "fibre_run": "fibre.summary.json",
  "complete": true
}
JSON
echo "calibrate-all: wrote $dest"
