#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora into a folder of the build (never into the repository):
# our scenes/ and meshes, ../shared's scenes and images (copied, not committed), small images and
# partial renders made by the fuzz build's own programs, and a few hand-written inputs for the
# text parsers. Usage: tools/fuzz_seeds.sh BUILD_DIR   (seeds land in BUILD_DIR/seeds/<target>/)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: tools/fuzz_seeds.sh BUILD_DIR}
bin=$build/bin
seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{fuzz_scene,fuzz_ply,fuzz_obj,fuzz_serialized,fuzz_exr_part,fuzz_image_read,fuzz_tonemap_options}
shared=$root/../shared
# Seeds larger than this are left out (libFuzzer would only read their first -max_len bytes).
small() { [[ $(stat -c %s "$1") -le ${2:-1048576} ]]; }

# Scenes: every XML we have; one with an include, a mesh and defaults, as a multi-file input
# (tests/fuzz/fuzz_scene.cpp: "--- NAME" lines separate the files).
n=0
for f in "$root"/scenes/*.xml "$shared"/scenes/*/*.xml; do
  [[ -f $f ]] && cp "$f" "$seeds/fuzz_scene/scene$((n++)).xml"
done
cat > "$seeds/fuzz_scene/multi_file" <<'XML'
<scene version="0.6.0">
  <default name="r" value="0.5"/>
  <include filename="inc.xml"/>
  <bsdf type="diffuse" id="white"><rgb name="reflectance" value="$r, $r, $r"/></bsdf>
  <shape type="ply"><string name="filename" value="m.ply"/><ref id="white"/>
    <transform name="toWorld"><scale value="2"/><rotate y="1" angle="30"/>
      <matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/><translate x="1"/></transform></shape>
  <shape type="obj"><string name="filename" value="m.obj"/>
    <emitter type="area"><spectrum name="radiance" value="400:1, 700:2"/></emitter></shape>
  <shape type="sphere"><point name="center" x="0" y="1" z="0"/><float name="radius" value="1e-1"/>
    <bsdf type="twosided"><bsdf type="plastic"><srgb name="diffuseReflectance" value="#ff8000"/></bsdf></bsdf></shape>
</scene>
--- inc.xml
<scene version="0.6.0"><sensor type="perspective"><float name="fov" value="45"/>
  <transform name="toWorld"><lookAt origin="0,0,-5" target="0,0,0" up="0,1,0"/></transform>
  <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
</sensor><emitter type="constant"><rgb name="radiance" value="1"/></emitter></scene>
--- m.ply
ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
3 0 1 2
--- m.obj
v 0 0 0
v 1 0 0
v 0 1 0
vt 0 0
vn 0 0 1
f 1/1/1 2/1/1 3/1/1
XML

# Meshes.
for f in "$root"/scenes/*/*.obj "$shared"/scenes/*/*.obj "$shared"/scenes/*/*/*.obj; do
  [[ -f $f ]] && small "$f" 65536 && cp "$f" "$seeds/fuzz_obj/obj$((n++)).obj"
done
for f in "$shared"/scenes/*/*.ply "$shared"/scenes/*/*/*.ply; do
  [[ -f $f ]] && small "$f" 65536 && cp "$f" "$seeds/fuzz_ply/ply$((n++)).ply"
done
for f in "$root"/scenes/*/*.serialized "$shared"/scenes/*/*.serialized; do
  [[ -f $f ]] && small "$f" 65536 && cp "$f" "$seeds/fuzz_serialized/mesh$((n++)).serialized"
done
ply_header() {  # FORMAT: a quad with normals and uvs
  printf 'ply\r\nformat %s 1.0\ncomment fuzz seed\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\nelement face 1\nproperty list uchar uint vertex_indices\nelement other 1\nproperty list int short junk\nend_header\n' "$1"
}
{ ply_header ascii; printf '0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n4 0 1 2 3\n2 7 8\n'; } \
  > "$seeds/fuzz_ply/quad_ascii.ply"
# The same quad in both binary encodings (perl is in every Debian: perl-base is essential).
for e in little big; do
  o=$([[ $e == little ]] && echo '<' || echo '>')
  { sed "s/ascii/binary_${e}_endian/;/^end_header/q" "$seeds/fuzz_ply/quad_ascii.ply"
    perl -e "print pack('f${o}32', 0,0,0,0,0,1,0,0, 1,0,0,0,0,1,1,0, 1,1,0,0,0,1,1,1, 0,1,0,0,0,1,0,1);
             print pack('C', 4), pack('L${o}4', 0, 1, 2, 3), pack('l${o}', 2), pack('s${o}2', 7, 8);"
  } > "$seeds/fuzz_ply/quad_$e.ply"
done

# Images: small shared ones, and what our own programs write (parts with the Darkroom header,
# a merged part, every output format and EXR compression).
for f in "$shared"/hdr/*.exr "$shared"/hdr/*.hdr; do
  if [[ -f $f ]] && small "$f" 65536; then
    cp "$f" "$seeds/fuzz_image_read/"
    cp "$f" "$seeds/fuzz_exr_part/"
  fi
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export ASAN_OPTIONS=detect_leaks=0  # the programs only make seeds here
"$bin/hdrgen" --width 24 --height 16 -o "$tmp/sky.exr" > /dev/null
for s in 0 1; do
  "$bin/render" "$root/scenes/cornell_box.xml" -D res=8 --spp 2 --sample-offset $((2 * s)) -q \
    --threads 1 -o "$tmp/part$s.exr" > /dev/null
done
"$bin/exrmerge" "$tmp/part0.exr" "$tmp/part1.exr" -o "$tmp/merged.exr" > /dev/null
cp "$tmp"/part*.exr "$tmp/merged.exr" "$seeds/fuzz_exr_part/"
cp "$tmp/sky.exr" "$tmp/merged.exr" "$seeds/fuzz_image_read/"
for c in none rle zips piz pxr24 b44 dwaa; do
  "$bin/tonemap" "$tmp/sky.exr" --format exr --compression $c --half --outdir "$tmp/$c" > /dev/null
  cp "$tmp/$c/sky.reinhard.exr" "$seeds/fuzz_image_read/sky_$c.exr"
done
for fmt in hdr pfm tif png jpg; do
  "$bin/tonemap" "$tmp/sky.exr" --format $fmt --outdir "$tmp/$fmt" > /dev/null
  cp "$tmp/$fmt/sky.reinhard.$fmt" "$seeds/fuzz_image_read/"
done

# Option values: each line goes to every parser.
printf '%s\n' reinhard rec709 drago '0.2,0.7,0.1' ' 1e-3 , 2 ,0 ' all reinhard-local,durand \
  durand drago clamp zero keep-negative srgb gamma linear direct deriche decimated \
  '0-64,128-256' '0-1' '' > "$seeds/fuzz_tonemap_options/values"
echo "fuzz seeds: $(find "$seeds" -type f | wc -l) files in $seeds"
