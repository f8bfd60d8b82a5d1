#!/usr/bin/env bash
# Renders the images of the default signer in this folder (front, three-quarter, face,
# eyes open and closed, each hand, signing) and the contact sheets of the eight example signs in signs/.
#   docs/images/render.sh            # uses target/release/gebaar (cargo build --release)
#   GEBAAR=target/debug/gebaar docs/images/render.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
bin="${GEBAAR:-target/release/gebaar}"
out=docs/images
still=examples/signs/maybe.signstep.xml # t = 0: the neutral pose
r() { "$bin" render "$@" --png-compression best; }
r "$still" --at 0 --size 640x480 --camera-pos 0,1.3,1.6 --look-at 0,1.3,0 --fov 38 -o "$out/default-front.png"
r examples/signs/home.signstep.xml --at 0.8 --size 640x480 --camera-pos -0.9,1.4,1.3 --look-at 0,1.3,0.05 --fov 38 -o "$out/default-three-quarter.png"
r "$still" --at 0 --size 640x480 --camera-pos 0,1.62,0.62 --look-at 0,1.615,0.07 --fov 22 -o "$out/default-face.png"
r "$still" --at 0 --size 640x480 --camera-pos -0.75,0.80,0.12 --look-at -0.23,0.79,0.0 --fov 24 -o "$out/default-right-hand.png"
r "$still" --at 0 --size 640x480 --camera-pos 0.75,0.80,0.12 --look-at 0.23,0.79,0.0 --fov 24 -o "$out/default-left-hand.png"
# The eyes open and closed (the lids at `LID_CLOSED`), by the renderer's example.
eyes=$(mktemp -d)
trap 'rm -rf "$eyes"' EXIT
cargo run -q --release -p gebaar-render --example face_closeup -- "$eyes"
cp "$eyes/lids-open.png" "$out/default-lids-open.png"
cp "$eyes/lids-closed.png" "$out/default-lids-closed.png"
r examples/signs/thank-you.signstep.xml --at 0.6 --size 640x480 --camera signing -o "$out/default-signing-thank-you.png"
for s in dont-know hello home maybe no thank-you weight yes; do
  r examples/signs/$s.signstep.xml --size 320x240 --contact-sheet "$out/signs/$s.png"
  echo "$s"
done
