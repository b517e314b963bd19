#!/usr/bin/env bash
# Writes scenes/textures/env_spheres_sky.exr (256 x 128, half float, lat-long, row 0 = +y), the
# environment of scenes/env_spheres.xml: a sky gradient over a checkered ground, with marks placed
# so that a wrong orientation cannot go unseen in a comparison with Cycles — a small bright "sun"
# (radiance 50, 40, 28; 6 x 6 texels, about 35 degrees up, behind the camera and to its left), a
# red pole in front of the camera (behind the spheres) and a green block towards -x. It is not
# symmetric in u or v, and the sun makes importance sampling matter. Needs oiiotool.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
oiiotool \
  --pattern fill:top=0.25,0.4,0.9:bottom=0.85,0.9,1.0 256x64 3 \
  --pattern checker:width=16:height=8:color1=0.3,0.25,0.18:color2=0.12,0.12,0.1 256x64 3 \
  --mosaic 1x2 \
  --pattern constant:color=50,40,28 6x6 3 --swap --paste +23+36 \
  --pattern constant:color=1.5,0.15,0.1 4x44 3 --swap --paste +132+20 \
  --pattern constant:color=0.1,0.8,0.15 12x20 3 --swap --paste +188+40 \
  --attrib darkroom:generator "tools/cycles/env_spheres_sky.sh" \
  -d half --compression zip -o "$repo/scenes/textures/env_spheres_sky.exr"
