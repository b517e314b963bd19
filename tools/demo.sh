#!/usr/bin/env bash
# Fresh machine -> the main job: installs dependencies, builds Release into build/, renders the
# Cornell box of scenes/ as two partial renders in parallel, merges them exactly, and tone-maps
# the result with every operator into out/. Also tone-maps the procedural sky scene (hdrgen),
# whose 30 stops the Cornell box does not reach, with a contact sheet of every operator.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j 2
mkdir -p out
tools/render_parts.sh scenes/cornell_box.xml 2 256 out/cornell_box.exr
build/bin/tonemap out/cornell_box.exr --op all --outdir out -v
build/bin/hdrgen --width 1024 --height 768 -o out/sky.exr
build/bin/tonemap out/sky.exr --op all --outdir out --sheet out/sky_sheet.png
ls -l out
