#!/usr/bin/env bash
# Renders the SiGML contact sheets in this folder: ten NGT signs of different kinds from the
# shared corpus (../shared/testdata/notation/sigml/performs_NGT, see its MANIFEST for the
# source and licence) on the default avatar and on JinLOA4.
#   docs/images/sigml/render.sh            # uses target/release/gebaar (cargo build --release)
#   GEBAAR=target/debug/gebaar docs/images/sigml/render.sh
set -euo pipefail
cd "$(dirname "$0")/../../.."
data="${GEBAAR_TESTDATA:-../shared/testdata}"
ngt="$data/notation/sigml/performs_NGT"
jin="$data/avatars/x3d/jin/JinLOA4.x3d"
bin="${GEBAAR:-target/release/gebaar}"
out=docs/images/sigml
# kind: one-hand contact, two-hand symmetric, constellation, circle, repetition.
signs=(MOEDER VADER WATER AUTO HUIS BOEK FIETS KOFFIE HALLO WERKEN)
for s in "${signs[@]}"; do
  "$bin" render "$ngt/$s.sigml" --size 240x180 --contact-sheet "$out/default-$s.png" 2>/dev/null
  "$bin" render "$ngt/$s.sigml" --avatar "$jin" --size 240x180 --contact-sheet "$out/jin-$s.png" 2>/dev/null
  echo "$s"
done
