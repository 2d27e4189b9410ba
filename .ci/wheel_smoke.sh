#!/usr/bin/env bash
# CI (issue 10): build the wheel, install it into a fresh venv outside the repo and, from an
# empty folder: cosim examples; a copied diagram with extends + an FMU + a modules: block;
# cosim report --cases quick.
set -euo pipefail
REPO="$(cd "$(dirname "$0")/.." && pwd)"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
python3 -m venv "$WORK/venv"
"$WORK/venv/bin/python" -m pip install --quiet --upgrade pip build
"$WORK/venv/bin/python" -m build --wheel --outdir "$WORK/dist" "$REPO" >/dev/null
"$WORK/venv/bin/python" -m pip install --quiet "$(ls "$WORK"/dist/*.whl)[report]"
mkdir "$WORK/empty" && cd "$WORK/empty"
C="$WORK/venv/bin/cosim"
"$C" --help >/dev/null
"$C" examples ex
sed -n '/```python/,/```/p' "$REPO/docs/writing-blocks.md" | sed '1d;$d' | sed '/^```/,$d' > pendulum.py
cat > mine.yaml <<'YAML'
name: mine
extends: ex/diagrams/fmu/rac_afc_harmonic_motor_fmu_me.yaml
modules: [pendulum.py]
simulation: {stop_time: 0.2}
blocks:
  tq: {type: constant, params: {value: 0.0}}
  pend: {type: pendulum}
connections: [tq.y -> pend.u]
YAML
"$C" validate mine.yaml
"$C" run mine.yaml -o mine.mcap -q
"$C" trace layout mine.mcap -o layout.json
"$C" report --cases quick --stop-time 1 -o rep
test -s rep/report.md
echo "wheel smoke test: ok"
