#!/usr/bin/env bash
# Proportional loading through the shipped --paper points of the 63 um RVE #1 (2026-12-15):
# the loading paths compared where path B dropped (B0.2, B0.5) and at A0.3.
B=/work/paper10/biaxial_envelope
S=/work/main/docs/results/envelope_paper_63um/cases
run() {  # id through rate
  d=/work/paper10/p63/$1; mkdir -p $d
  [ -f $d/summary.json ] && grep -q '"complete": true' $d/summary.json && return
  r=$(python3 -c "import json;d=json.load(open('$S/$2/summary.json'));print(d['tau23_Pa']/d['sigma22_Pa'])")
  echo "$(date +%T) start $1 ratio $r" >> /work/paper10/p63/log
  $B --crackle-sweep-case --id $1 --path proportional --target $r --fraction 0 --seed 1 --size-um 63 --rate $3 --dt-factor 1 \
     --out $d --parameters /work/main/data/parameters --sigma0 1000000 --threads 1 --checkpoint-every 100000 > $d/log.txt 2>&1
  rc=$?
  echo "$(date +%T) end $1 rc $rc $(tail -1 $d/log.txt)" >> /work/paper10/p63/log
}
case $1 in
  1) run s1_PB0.2 s1_B0.2 3.33e-05; run s1_PB0.5 s1_B0.5 3.33e-05 ;;
  2) run s1_PA0.3 s1_A0.3 3.33e-05 ;;
esac
