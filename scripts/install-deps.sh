#!/usr/bin/env bash
# Installs what crackle needs to build, test and run its examples, with apt-get (Debian 12).
# Idempotent: when every package is already installed it changes nothing and needs no root.
set -euo pipefail

packages=(
  cmake make g++ ccache   # build (ccache: reruns in CI reuse objects)
  libeigen3-dev libfmt-dev nlohmann-json3-dev  # the library's dependencies
  doctest-dev             # tests
  libcli11-dev            # example command lines
  libbenchmark-dev        # bench/
  librsvg2-bin            # rsvg-convert: PNG copies of the SVG pictures (optional at run time)
  python3                 # bench/rve_pareto.py and its ctests (skipped without Python)
  openmpi-bin libopenmpi-dev  # optional: sweeps over MPI ranks (found by CMake; tested when present)
)

if ! command -v dpkg-query >/dev/null 2>&1; then
  echo "install-deps: not a Debian system; install these yourself: ${packages[*]}" >&2
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install-deps: missing ${missing[*]}, and installing needs root or sudo" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
apt=("${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -qq -o Dpkg::Use-Pty=0)
if ! { "${apt[@]}" update && "${apt[@]}" install -y --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
  cat "$log" >&2
  echo "install-deps: apt-get failed" >&2
  exit 1
fi
