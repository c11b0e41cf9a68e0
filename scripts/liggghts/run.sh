#!/usr/bin/env bash
# LIGGGHTS (Debian's package) on the seed's bed preparation, in.deposit beside this
# script: the peer of `cargo run --release --example deposit -- --3d`
# (docs/performance.md). LIGGGHTS is optional; fluidbed never needs it.
#
#   bash scripts/liggghts/run.sh [OUTDIR]     # run in OUTDIR (default: a new temporary folder)
#   KN=1.28e6 bash scripts/liggghts/run.sh    # another normal stiffness (N/m)
#   bash scripts/liggghts/run.sh --ensure     # only make sure LIGGGHTS is installed
#
# Without a `liggghts` command it installs Debian's package (apt-get, as root or through
# sudo -n). If that is impossible it says how to install it and exits with status 3.
# Prints the settle time, the bed height and porosity (measured as the deposit example
# measures them), and the particle-steps per CPU second of the liggghts process over the
# timed steps of the settled bed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

install_hint() {
  cat >&2 <<'MSG'
LIGGGHTS is not installed and could not be installed here. On Debian or Ubuntu:
  sudo apt-get update && sudo apt-get install liggghts
then run this script again.
MSG
}

ensure_liggghts() {
  command -v liggghts >/dev/null 2>&1 && return 0
  command -v apt-get >/dev/null 2>&1 || return 1
  local as_root=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null || return 1
    as_root=(sudo -n)
  fi
  echo "installing Debian's liggghts package..." >&2
  "${as_root[@]}" apt-get update -qq >/dev/null 2>&1 || return 1
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts \
    >/dev/null 2>&1 || return 1
  command -v liggghts >/dev/null 2>&1
}

if ! ensure_liggghts; then
  install_hint
  exit 3
fi
[ "${1:-}" = "--ensure" ] && exit 0

out=${1:-$(mktemp -d "${TMPDIR:-/tmp}/liggghts_deposit_XXXXXX")}
mkdir -p "$out"
cp "$here/in.deposit" "$here/cpu_mark.sh" "$out/"
cd "$out"
# cpu_mark.sh appends: start every run with an empty log, so no earlier run's marks
# are read.
: > cpu_marks.log
liggghts -in in.deposit -var kn "${KN:-1.28e5}" -log log.deposit > out.deposit 2>&1 || {
  echo "liggghts failed; see $out/out.deposit" >&2
  exit 1
}

python3 - "$out" <<'PY'
import math, re, sys
from pathlib import Path

out = Path(sys.argv[1])
text = (out / "out.deposit").read_text()
width, depth = 0.15, 0.004

settled = re.search(r"^(SETTLED|NOT_SETTLED) t=(\S+)", text, re.M)
dense = re.search(r"^DENSE steps=(\d+)", text, re.M)
marks = dict(re.findall(r"^(\w+) cpu=([0-9.]+)", (out / "cpu_marks.log").read_text(), re.M))
loops = re.findall(r"Loop time of (\S+) on \d+ procs for (\d+) steps", text)

# Bed height and porosity as dem_contact::bed::measure computes them: mean top of the
# columns of width d (as many as fit), and 1 - solid fraction of the slab from 0.02 m to
# that height - 0.02 m, spheres cut exactly by the slab planes.
lines = (out / "final.dump").read_text().splitlines()
head = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
cols = lines[head].split()[2:]
ix, iy, ir = cols.index("x"), cols.index("y"), cols.index("radius")
spheres = [(float(v[ix]), float(v[iy]), float(v[ir]))
           for v in (l.split() for l in lines[head + 1:] if l.strip())]
d = 2 * max(r for _, _, r in spheres)
n_col = max(1, int(width / d))
tops = [0.0] * n_col
for x, y, r in spheres:
    k = min(n_col - 1, int(x / (width / n_col)))
    tops[k] = max(tops[k], y + r)
height = sum(tops) / n_col
top = max(y + r for _, y, r in spheres)

def cap(yc, r, a, b):
    lo, hi = max(yc - r, a), min(yc + r, b)
    if hi <= lo:
        return 0.0
    f = lambda y: math.pi * (r * r * (y - yc) - (y - yc) ** 3 / 3.0)
    return f(hi) - f(lo)

a, b = 0.02, height - 0.02
porosity = 1 - sum(cap(y, r, a, b) for _, y, r in spheres) / (width * depth * (b - a))

state = "yes" if settled and settled.group(1) == "SETTLED" else "no"
print(f"liggghts settle_time {float(settled.group(2)) if settled else float('nan'):.4f} s (settled: {state})")
print(f"liggghts bed_height {height:.4f} m, top particle {top:.4f} m, porosity {porosity:.4f}")
cpu = float(marks["dense_end"]) - float(marks["dense_start"]) if len(marks) == 2 else 0.0
if dense and cpu > 0:
    steps = int(dense.group(1))
    timed = [float(w) for w, n in loops if int(n) == steps]
    wall = timed[-1] if timed else float("nan")
    rate = len(spheres) * steps / cpu
    print(f"liggghts dense {steps} steps: {cpu:.2f} CPU s, wall {wall:.2f} s, "
          f"{rate:.4e} particle-steps per CPU second")
else:
    print("liggghts dense: no CPU time measured (see cpu_marks.log)")
PY
echo "outputs in $out"
