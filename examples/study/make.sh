#!/usr/bin/env bash
# Simulates the example study's recordings with `swayid simulate`: two
# subjects, eyes open and eyes closed (a higher proprioceptive weight Wp
# with eyes closed: 0.7 against 0.5), 4 cycles of prts-80 at 100 Hz with
# pink torque noise; the truth of each in truth/ (not a recording: batch reads only this folder). Run from anywhere; needs `swayid` on PATH
# (cargo install --path .) or SWAYID=path/to/swayid.
set -euo pipefail
cd "$(dirname "$0")"
swayid="${SWAYID:-swayid}"
mkdir -p truth
sim() { # file mass height Wp seed
  "$swayid" simulate --preset prts-80 --cycles 4 --sample-rate 100 --amplitude-pp 1 \
    --mass "$2" --height "$3" --param "Wp=$4" --noise-torque 2 --seed "$5" \
    --truth-out "truth/$1.json" > "$1"
}
sim s01_eo.csv 75 1.80 0.5 1
sim s02_eo.csv 62 1.68 0.5 2
sim s01_ec.csv 75 1.80 0.7 3
sim s02_ec.csv 62 1.68 0.7 4
echo "wrote 4 recordings in $(pwd); now: swayid batch $(pwd)"
