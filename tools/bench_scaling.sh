#!/usr/bin/env bash
# How render's cost grows with the scene, against Blender Cycles 3.4 in the same run: load (mesh
# files), BVH and tracing time and peak memory against the triangle count, the pixel count and the
# thread count; the time to Cycles' RMSE on a heavy scene; instancing's memory. The scenes are
# written by tools/heavy_scene into the work folder (never into the repository), a field of
# 441 rock meshes in binary PLY files on a ground quad under a uniform sky, diffuse and two-sided
# diffuse (tools/cycles/heavy_scene.py builds Cycles' twin from the same files). A benchmark, not
# a test: it prints tables and writes a CSV and charts.
#
# Usage: tools/bench_scaling.sh [--only load,triangles,pixels,threads,heavy,instances]
#          [--triangles "1e4 1e5 1e6 1e7"] [--pixels "128 256 512 1024 2048"]
#          [--heavy-spps "4 16 64"] [--runs 3] [--compare BIN] [--no-cycles] [--out DIR] [--save]
#   --compare BIN  the load section also times another render binary, alternated run by run
#   --save         copy the CSV and charts into tools/bench/ (what docs/performance.md shows)
# Environment: BUILD_DIR as for the other benchmarks (tools/bench/bench_lib.sh).
#
# What is timed. Ours: `render --stats` (scene_load_s: XML, mesh files, hash; bvh_build_s;
# render_s: tracing; the same phases' process CPU seconds, all threads, which other work on the
# machine inflates less than their wall seconds; bvh_mb, what Embree holds), peak RSS of the
# process, and its wall time. Cycles: the EXR's
# cycles.ViewLayer.synchronization_time (scene sync and BVH) and render_time (sampling), its own
# peak memory from its log, and the Blender process's peak RSS; Blender's start-up and the
# Python import of the PLY files are outside its render job (total_time). Depth 8 (Cycles
# max_bounces 6), ours with --sampler sobol. The RMSE of a render is measured from its twin of
# another seed: rms(a - b) / sqrt(2), relative to the image mean.
set -euo pipefail
export LC_NUMERIC=C
repo=$(cd "$(dirname "$0")/.." && pwd)
script=bench_scaling.sh
source "$repo/tools/bench/bench_lib.sh"

only="load,triangles,pixels,threads,heavy,instances" triangles="1e4 1e5 1e6 1e7"
pixels="128 256 512 1024 2048" heavy_spps="4 16 64" runs=3 compare="" cycles=1
out="$repo/out/bench_scaling" save=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --only) only=${2:?}; shift 2 ;;
    --triangles) triangles=${2:?}; shift 2 ;;
    --pixels) pixels=${2:?}; shift 2 ;;
    --heavy-spps) heavy_spps=${2:?}; shift 2 ;;
    --runs) runs=${2:?}; shift 2 ;;
    --compare) compare=$(cd "$(dirname "$2")" && pwd)/$(basename "$2"); shift 2 ;;
    --no-cycles) cycles=0; shift ;;
    --out) out=${2:?}; shift 2 ;;
    --save) save=1; shift ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "$script: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
wants() { [[ ",$only," == *",$1,"* ]]; }
[[ $cycles -eq 1 ]] && bench_require_tools blender
bench_require_tools gnuplot
bench_build render heavy_scene bench_rmse
mkdir -p "$out"
out=$(cd "$out" && pwd)
csv=$out/bench_scaling.csv
echo "section,renderer,triangles,pixels,threads,spp,seed,load_s,bvh_s,trace_s,job_s,wall_s,rss_mb,own_peak_mb,rel_rmse,load,load_cpu_s,bvh_cpu_s,trace_cpu_s,bvh_mb,proc_cpu_s" > "$csv"
echo "$script: $(nproc) cores; $(uptime); commit $(git -C "$repo" rev-parse --short HEAD)"
cd "$out"

# scene DIR ARGS...: a heavy_scene scene, written once per set of arguments
scene() {
  local dir=$1; shift
  [[ -f $dir/scene.xml ]] || "$bin/heavy_scene" -o "$dir" "$@" | sed 's/^/  /'
}
count() { awk -v t="$1" 'BEGIN { printf "%d", t }'; }  # 1e6 -> 1000000

# ours SECTION SCENE RES SPP SEED THREADS [BIN]: one render; a CSV row; sets trace/job/wall/rss
ours() {
  local section=$1 xml=$2 res=$3 spp=$4 seed=$5 threads=$6 binary=${7:-$bin/render} l start end
  l=$(load)
  start=$EPOCHREALTIME
  /usr/bin/time -f "%M %U %S" -o rss.txt "$binary" "$xml" -D res="$res" --spp "$spp" --seed "$seed" \
    --sampler sobol --threads "$threads" -q --stats -o "ours_${res}_${spp}_$seed.exr" > stats.txt
  end=$EPOCHREALTIME
  wall=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')
  read -r rss cpu <<< "$(awk '{ printf "%.1f %.2f", $1 / 1024, $2 + $3 }' rss.txt)"
  read -r load_s bvh trace load_cpu bvh_cpu trace_cpu bvh_mb <<< "$(awk '{ v[$1] = $2 }
    END { print v["scene_load_s"], v["bvh_build_s"], v["render_s"], v["scene_load_cpu_s"],
      v["bvh_build_cpu_s"], v["render_cpu_s"], v["bvh_mb"] }' stats.txt)"
  job=$(awk -v a="$load_s" -v b="$bvh" -v c="$trace" 'BEGIN { printf "%.3f", a + b + c }')
  echo "$section,ours,$tris,$((res * res)),$threads,$spp,$seed,$load_s,$bvh,$trace,$job,$wall,$rss,,,$l,$load_cpu,$bvh_cpu,$trace_cpu,$bvh_mb,$cpu" >> "$csv"
}

# cycles SECTION SCENE RES SPP SEED THREADS: the twin; a CSV row; sets the same variables
seconds() { awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; printf "%.3f", s }' <<< "$1"; }
cycles() {
  local section=$1 xml=$2 res=$3 spp=$4 seed=$5 threads=$6 l header sync total own
  l=$(load)
  /usr/bin/time -f "%e %M %U %S" -o time.txt blender -b --factory-startup --python \
    "$repo/tools/cycles/heavy_scene.py" -- --scene "$xml" --out "cycles_${res}_${spp}_$seed.exr" \
    --spp "$spp" --res "$res" --max-bounces 6 --seed "$seed" --threads "$threads" > cycles.log 2>&1 ||
    { tail -n 5 cycles.log >&2; echo "$script: Cycles failed" >&2; exit 1; }
  read -r wall rss cpu <<< "$(awk '{ printf "%s %.1f %.2f", $1, $2 / 1024, $3 + $4 }' time.txt)"
  header=$(oiiotool --info -v "cycles_${res}_${spp}_$seed.exr")
  sync=$(seconds "$(sed -n 's/.*cycles\.ViewLayer\.synchronization_time: "\(.*\)".*/\1/p' <<< "$header")")
  trace=$(seconds "$(sed -n 's/.*cycles\.ViewLayer\.render_time: "\(.*\)".*/\1/p' <<< "$header")")
  job=$(seconds "$(sed -n 's/.*cycles\.ViewLayer\.total_time: "\(.*\)".*/\1/p' <<< "$header")")
  own=$(grep -o 'Peak:[0-9.]*M' cycles.log | tr -dc '0-9.\n' | sort -n | tail -n 1)
  echo "$section,cycles,$tris,$((res * res)),$threads,$spp,$seed,,$sync,$trace,$job,$wall,$rss,$own,,$l,,,,,$cpu" >> "$csv"
}

# table SECTION: the section's rows, medians over runs
table() {
  echo "  renderer triangles pixels threads spp | load_s bvh_s trace_s job_s wall_s | peak_MB (Cycles' own) | CPU s: load bvh trace | Embree MB"
  awk -F, -v s="$1" '$1 == s { k = $2 " " $3 " " $4 " " $5 " " $6; if (!(k in n)) order[++m] = k; i = ++n[k]
      for (c = 8; c <= 20; ++c) v[k, c, i] = $c }
    function median(k, c,   i, j, a, t, cnt) { cnt = 0
      for (i = 1; i <= n[k]; ++i) if (v[k, c, i] != "") a[++cnt] = v[k, c, i] + 0
      if (cnt == 0) return "-"
      for (i = 1; i <= cnt; ++i) for (j = i + 1; j <= cnt; ++j) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
      return cnt % 2 ? a[(cnt + 1) / 2] : (a[cnt / 2] + a[cnt / 2 + 1]) / 2 }
    END { for (o = 1; o <= m; ++o) { k = order[o]
      printf "  %-40s | %6s %6s %7s %6s %6s | %7s (%s) | %s %s %s | %s\n", k, median(k, 8), median(k, 9), median(k, 10), median(k, 11), median(k, 12), median(k, 13), median(k, 14), median(k, 17), median(k, 18), median(k, 19), median(k, 20) } }' "$csv"
}

heavy=$out/scenes/heavy_2m
scene "$heavy" --triangles 2040000
tris=$(awk '/^element face/ { s += $3 } END { print s }' "$heavy"/meshes/*.ply)
mb=$(du -cb "$heavy"/meshes/*.ply | tail -n 1 | awk '{ printf "%.1f", $1 / 1e6 }')

if wants load; then
  echo "== load: $tris triangles in $(ls "$heavy"/meshes | wc -l) PLY files, $mb MB; $runs runs alternated"
  for ((r = 1; r <= runs; ++r)); do
    for threads in 1 2; do
      ours load "$heavy/scene.xml" 16 1 1 "$threads"
      [[ -n $compare ]] && ours load_compare "$heavy/scene.xml" 16 1 1 "$threads" "$compare"
    done
  done
  for s in load load_compare; do
    awk -F, -v s="$s" -v mb="$mb" -v t="$tris" '$1 == s { k = $5; i = ++n[k]; l[k, i] = $8; b[k, i] = $9; lc[k, i] = $17; bc[k, i] = $18 }
      function med(a, k, n,   i, j, x, tmp) { for (i = 1; i <= n; ++i) x[i] = a[k, i]
        for (i = 1; i <= n; ++i) for (j = i + 1; j <= n; ++j) if (x[j] < x[i]) { tmp = x[i]; x[i] = x[j]; x[j] = tmp }
        return n % 2 ? x[(n + 1) / 2] : (x[n / 2] + x[n / 2 + 1]) / 2 }
      END { for (k in n) { lm = med(l, k, n[k]); bm = med(b, k, n[k]); lcm = med(lc, k, n[k]); bcm = med(bc, k, n[k])
        printf "  %-12s --threads %s: load %.3f s = %.0f MB/s, %.2f M triangles/s (CPU %.3f s: %.0f MB per CPU-s); BVH %.3f s = %.2f M triangles/s (CPU %.3f s: %.2f M triangles per CPU-s)\n", s, k, lm, mb / lm, t / lm / 1e6, lcm, mb / lcm, bm, t / bm / 1e6, bcm, t / bcm / 1e6 } }' "$csv"
  done
fi

if wants triangles; then
  echo "== triangles: 441 rocks + ground, 256x256, 16 spp, 2 threads"
  for t in $triangles; do
    n=$(count "$t")
    scene "$out/scenes/tri_$n" --triangles "$n"
    tris=$(awk '/^element face/ { s += $3 } END { print s }' "$out/scenes/tri_$n"/meshes/*.ply)
    ours triangles "$out/scenes/tri_$n/scene.xml" 256 16 1 2
    [[ $cycles -eq 1 ]] && cycles triangles "$out/scenes/tri_$n/scene.xml" 256 16 1 2
  done
  table triangles
fi

tris=$(awk '/^element face/ { s += $3 } END { print s }' "$heavy"/meshes/*.ply)
if wants pixels; then
  echo "== pixels: the heavy scene, 4 spp, 2 threads"
  for res in $pixels; do
    ours pixels "$heavy/scene.xml" "$res" 4 1 2
    [[ $cycles -eq 1 ]] && cycles pixels "$heavy/scene.xml" "$res" 4 1 2
  done
  table pixels
fi

if wants threads; then
  echo "== threads: the heavy scene, 512x512, 16 spp"
  for threads in 1 2; do
    ours threads "$heavy/scene.xml" 512 16 1 "$threads"
    [[ $cycles -eq 1 ]] && cycles threads "$heavy/scene.xml" 512 16 1 "$threads"
  done
  table threads
fi

if wants heavy; then
  echo "== heavy: 512x512, depth 8, spp $heavy_spps, seeds 1 and 2 each, alternated"
  if [[ $cycles -eq 1 ]]; then  # what Blender's processes spend before any scene: start and quit
    /usr/bin/time -f "%e %U %S" -o time.txt blender -b --factory-startup --python-expr "import bpy" > /dev/null 2>&1
    awk -v l="$(load)" '{ printf "  Blender start-up and exit alone: %.2f s wall, %.2f s CPU (load %s)\n", $1, $2 + $3, l }' time.txt
  fi
  for spp in $heavy_spps; do
    for seed in 1 2; do
      ours heavy "$heavy/scene.xml" 512 "$spp" "$seed" 2
      [[ $cycles -eq 1 ]] && cycles heavy "$heavy/scene.xml" 512 "$spp" "$seed" 2
    done
    for who in ours cycles; do
      [[ -f ${who}_512_${spp}_1.exr ]] || continue
      # rel RMSE of one render, from its twin: bench_rmse's rmse against the twin is rms(a - b)
      rel=$("$bin/bench_rmse" "${who}_512_${spp}_1.exr" "${who}_512_${spp}_2.exr" "${who}_512_${spp}_2.exr" |
        awk '{ print $2 / sqrt(2) / $10 }')
      awk -F, -v OFS=, -v w="$who" -v s="$spp" -v r="$rel" '$1 == "heavy" && $2 == w && $6 == s { $15 = r } 1' "$csv" > csv.tmp
      mv csv.tmp "$csv"
    done
  done
  table heavy
  echo "  relative RMSE of one render (from its twin) and the equal-RMSE time ratio ours / Cycles, our"
  echo "  time at Cycles' RMSE by log-log interpolation between our rungs (beyond them, the rate of the"
  echo "  nearest two); 'job': ours load + BVH + tracing against Cycles' render job; 'proc': both processes;"
  echo "  'proc CPU': both processes' CPU seconds (Blender's include its start-up and PLY import)"
  awk -F, '$1 == "heavy" && $7 == 1 { k = $2; i = ++n[k]; spp[k, i] = $6; r[k, i] = log($15); job[k, i] = log($11); proc[k, i] = log($12); cpu[k, i] = log($21) }
    function at(t, lr,   i, j) { j = 1
      for (i = 1; i < n["ours"]; ++i) if ((r["ours", i] - lr) * (r["ours", i + 1] - lr) <= 0) { j = i; break }
      if (i == n["ours"]) j = (lr > r["ours", 1]) ? 1 : n["ours"] - 1
      return exp(t["ours", j] + (lr - r["ours", j]) * (t["ours", j + 1] - t["ours", j]) / (r["ours", j + 1] - r["ours", j])) }
    END { for (i = 1; i <= n["ours"]; ++i) printf "  ours   %4d spp: rel RMSE %.4f, job %.2f s, process %.2f s, process CPU %.2f s\n", spp["ours", i], exp(r["ours", i]), exp(job["ours", i]), exp(proc["ours", i]), exp(cpu["ours", i])
      for (i = 1; i <= n["cycles"]; ++i) {
        printf "  cycles %4d spp: rel RMSE %.4f, job %.2f s, process %.2f s, process CPU %.2f s; ours at that RMSE / Cycles: job %.2f, proc %.2f, proc CPU %.2f\n", spp["cycles", i], exp(r["cycles", i]), exp(job["cycles", i]), exp(proc["cycles", i]), exp(cpu["cycles", i]), at(job, r["cycles", i]) / exp(job["cycles", i]), at(proc, r["cycles", i]) / exp(proc["cycles", i]), at(cpu, r["cycles", i]) / exp(cpu["cycles", i]) } }' "$csv"
fi

if wants instances; then
  echo "== instances of one 1e5-triangle rock against as many separate rocks, 256x256, 4 spp"
  for k in 1 10 100 1000; do
    scene "$out/scenes/inst_$k" --instances "$k" --triangles 100000
    tris=$((k * 100000))
    ours instances "$out/scenes/inst_$k/scene.xml" 256 4 1 2
    [[ $cycles -eq 1 ]] && cycles instances "$out/scenes/inst_$k/scene.xml" 256 4 1 2
    if [[ $k -le 100 ]]; then  # 1000 separate copies would be 10^8 triangles
      scene "$out/scenes/flat_$k" --rocks "$k" --triangles "$tris"
      ours flattened "$out/scenes/flat_$k/scene.xml" 256 4 1 2
    fi
  done
  echo "  instanced (triangles = instances x 1e5):"; table instances
  echo "  as separate meshes:"; table flattened
fi

# ---- charts: time and memory against triangles, time against pixels ----
plot() {  # plot SECTION XCOL XLABEL PNG
  for who in ours cycles; do
    awk -F, -v s="$1" -v w="$who" -v x="$2" '$1 == s && $2 == w { print $x, ($8 == "" ? "nan" : $8), $9, $10, $13, ($14 == "" ? "nan" : $14) }' "$csv" > "$who.dat"
  done
  [[ -s ours.dat ]] || return 0
  gnuplot <<EOF
set terminal pngcairo size 1100,440 font ",10"
set output "$out/$4"
set multiplot layout 1,2 title "$1: render vs Cycles 3.4, $(nproc) cores, load $(load) at the end; commit $(git -C "$repo" rev-parse --short HEAD)" noenhanced
set logscale xy
set grid
set key top left
set xlabel "$3"
set ylabel "seconds"
plot "ours.dat" using 1:2 with linespoints lw 2 title "ours load", \
     "ours.dat" using 1:3 with linespoints lw 2 title "ours BVH", \
     "ours.dat" using 1:4 with linespoints lw 2 title "ours tracing", \
     "cycles.dat" using 1:3 with linespoints lw 2 dt 2 title "Cycles sync + BVH", \
     "cycles.dat" using 1:4 with linespoints lw 2 dt 2 title "Cycles sampling"
set ylabel "peak memory (MB)"
plot "ours.dat" using 1:5 with linespoints lw 2 title "ours (process)", \
     "cycles.dat" using 1:5 with linespoints lw 2 dt 2 title "Blender process", \
     "cycles.dat" using 1:6 with linespoints lw 2 dt 2 title "Cycles' own"
unset multiplot
EOF
  echo "  chart: ${out#"$repo"/}/$4"
}
wants triangles && plot triangles 3 "triangles" bench_scaling_triangles.png
wants pixels && plot pixels 4 "pixels" bench_scaling_pixels.png
if [[ $save -eq 1 ]]; then
  cp "$csv" "$out"/bench_scaling_*.png "$repo/tools/bench/" 2>/dev/null || true
  echo "saved: tools/bench/bench_scaling.csv and the charts"
fi
echo "$script: done; $(uptime)"
