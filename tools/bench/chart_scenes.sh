# The chart scenes, shared by tools/chart_render.sh and tools/bench_error_per_sample.sh; source it
# after bench_lib.sh, with $repo set.
#
# chart_scenes RES: sets the array `scenes`, one entry per scene at a film of RES x RES:
#   name|our scene XML|Cycles script|Mitsuba max_depth (Cycles: max_bounces = max_depth - 2)|
#   our options|the Cycles script's own options
# Both renderers must render the same scene: where a scene has models Cycles lacks, its chart
# variant (a -D parameter) replaces them in ours, and the Cycles script builds that variant.
# - The Cornell box with Russian roulette from vertex 3 (-D rr=3; Mitsuba's default is 5): Cycles
#   roulettes from the first bounce (min_light_bounces 0); see scenes/cornell_box.xml for the gain.
# - torrey's box (../shared, a Mitsuba 0.6 file of 512^2): chart_torrey_xml writes a copy with the
#   film set and the mesh paths made absolute into the work folder ("@torrey" below).
# - veach_mis with material=none (Cycles' Glossy BSDF has no conductor Fresnel).
# - the bathroom with counter=plain (no marble in Cycles), square film (its fov is along x), at the
#   window panel's radiance 30 and 3000.
chart_scenes() {
  local r=$1
  scenes=(
    "cornell_d2|scenes/cornell_box.xml|tools/cycles/cornell_box.py|2|-D res=$r -D rr=3|"
    "cornell_d8|scenes/cornell_box.xml|tools/cycles/cornell_box.py|8|-D res=$r -D rr=3|"
    "env_spheres_d12|scenes/env_spheres.xml|tools/cycles/env_spheres.py|12|-D resx=$r -D resy=$r|"
    "torrey_d2|@torrey|tools/cycles/torrey_cbox.py|2||"
    "torrey_d8|@torrey|tools/cycles/torrey_cbox.py|8||"
    "veach_mis_d8|scenes/veach_mis.xml|tools/cycles/veach_mis.py|8|-D res=$r -D material=none|"
    "bathroom_r30_d8|scenes/bathroom.xml|tools/cycles/bathroom.py|8|-D res=$r -D height=$r -D counter=plain -D radiance=30|--radiance 30"
    "bathroom_r3000_d8|scenes/bathroom.xml|tools/cycles/bathroom.py|8|-D res=$r -D height=$r -D counter=plain -D radiance=3000|--radiance 3000"
  )
}

# chart_torrey_xml RES DIR: prints the path of torrey's cbox.xml copied into DIR with a RES x RES
# film and absolute mesh paths; nothing (and status 1) when ../shared is absent.
chart_torrey_xml() {
  local shared="$repo/../shared/scenes/torrey_cbox"
  [[ -f $shared/cbox.xml ]] || return 1
  shared=$(cd "$shared" && pwd)
  sed -e "s|name=\"width\" value=\"512\"|name=\"width\" value=\"$1\"|" \
      -e "s|name=\"height\" value=\"512\"|name=\"height\" value=\"$1\"|" \
      -e "s|value=\"meshes/|value=\"$shared/meshes/|" "$shared/cbox.xml" > "$2/torrey_cbox_$1.xml"
  echo "$2/torrey_cbox_$1.xml"
}
