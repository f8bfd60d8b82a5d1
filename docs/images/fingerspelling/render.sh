#!/usr/bin/env bash
# Renders the manual alphabet's contact sheets in this folder: every letter A–Z of
# crates/notation/data/alphabet.sigml at its hold, the camera close on the hand, on the
# default avatar and on JinLOA4 (../shared/testdata, see its MANIFEST for the source and
# licence).  The sheets are drawn by the example crates/cli/examples/fingerspelling_sheet.rs.
#   docs/images/fingerspelling/render.sh
#   GEBAAR_TESTDATA=/path/to/testdata docs/images/fingerspelling/render.sh
set -euo pipefail
cd "$(dirname "$0")/../../.."
data="${GEBAAR_TESTDATA:-../shared/testdata}"
jin="$data/avatars/x3d/jin/JinLOA4.x3d"
out=docs/images/fingerspelling
cargo build -q -p gebaar --example fingerspelling_sheet
sheet="${CARGO_TARGET_DIR:-target}/debug/examples/fingerspelling_sheet"
avatars=(default)
if [ -f "$jin" ]; then
  avatars+=("$jin")
else
  echo "skipped JinLOA4: $jin is missing (set GEBAAR_TESTDATA)" >&2
fi
for a in "${avatars[@]}"; do
  name=default
  [ "$a" = default ] || name=jin
  "$sheet" "$out/$name-alphabet.png" "$a" --size 200 2>/dev/null
  # J and Z move: the start and middle of each stroke and the end, from one camera.
  "$sheet" "$out/$name-JZ.png" "$a" --size 200 --columns 5 --letters JZ --movement 2>/dev/null
  echo "$out/$name-alphabet.png $out/$name-JZ.png"
done
