#!/usr/bin/env bash
# Speed against accuracy of `render`, charted: RMSE against a converged
# reference versus wall time, log-log, for ours with --strategy bsdf, light and mis (Sobol sampler)
# and for Blender Cycles 3.4, on each chart scene, same machine, same run. A benchmark, not a test.
#
# Usage: tools/chart_render.sh [--res 128] [--spps "4 16 64 256 1024"] [--ref-spp 4096]
#                              [--strategies "bsdf light mis"] [--repeat 1] [--only NAME,...]
#                              [--out DIR] [--save] [--replot] [--keep-ref]
#   --res N    every chart scene's film (N x N)
#   --strategies  which of ours to run (mis alone halves a big film's run)
#   --repeat R time every rung R times, ours and Cycles alternating; the medians are charted
#   --only A,B only these scenes; the CSV in --out keeps the other scenes' rows of an earlier run
#   --out DIR  where the CSV, PNGs and logs go (default out/chart_render)
#   --save     also copy the CSV and PNGs into tools/bench/ (the docs' copies)
#   --replot   render nothing: redraw the charts and ratios from the CSV in --out
#   --keep-ref reuse a scene's two references already in --out (same film, depth and --ref-spp:
#              the caller's word) instead of rendering them: what an unbiased change of ours
#              leaves alone, and the slowest part of a run
# Environment: BUILD_DIR as for the other benchmarks (tools/bench/bench_lib.sh).
#
# What is measured, per scene (tools/bench/chart_scenes.sh: our XML, a Cycles script with
# tools/cycles/cycles_common.py's command line, Mitsuba's max_depth, each one's options):
#  - reference: two renders of ours, MIS, Sobol, --ref-spp samples each, seeds 1000 and 2000. The
#    RMSE is against the first, minus its own error as estimated from the second (bench_rmse:
#    MSE - MSE(ref1, ref2) / 2). It is checked against Cycles' image mean (its two top-rung renders)
#    so that it is not merely self-consistent.
#  - the ladder: for each spp, ours bsdf, ours light, ours mis, Cycles, one after the other (so a
#    load change hits all alike), seed 1; with --repeat R that round R times (the same renders:
#    fixed seeds), each time the median of its R. Ours: wall = the whole `render` process (scene
#    load, BVH, tracing, EXR write), timed to the microsecond around /usr/bin/time (which gives the CPU
#    time and peak memory). Cycles: wall = the render job's time that Cycles writes into its EXR
#    (cycles.ViewLayer.total_time, in 10 ms steps: scene sync and BVH plus sampling), which
#    leaves out Blender's start-up, the Python scene building (OBJ import) and the EXR write; the
#    whole Blender process wall is in process_wall_s. cpu_s is user + system of the process.
#    job_s is the like of Cycles' render job for ours: scene load + BVH build + tracing (render
#    --stats), without the process start (~12 ms) and the EXR write (~10 ms at 128^2). The
#    ratios are given on every time base, and on the CPU seconds of both whole processes
#    ('cpu': on a machine others load, what each process was given to run matters less).
#  - Cycles' bias against our reference: one more Cycles render at the top rung with seed 2;
#    MSE(c1, c2) / 2 is Cycles' noise there, and what remains of its RMSE is bias (a floor its
#    curve flattens onto). The equal-RMSE ratios are given both against Cycles' RMSE as measured
#    and against its noise alone (the bias taken out), the latter being the stricter.
#  - equal-RMSE time ratio ours / Cycles at every Cycles rung: ours' time at that RMSE by log-log
#    interpolation between our rungs, or, outside them, by our power law t = a RMSE^k fitted over
#    our rungs of >= 16 spp. Target: <= 0.5 at every rung.
#  - paths/s and rays/s (render --stats, the top MIS rung; Cycles: pixels x spp / its sampling
#    time, rays not reported by Cycles), peak memory (max RSS of the process; Cycles' own peak
#    device memory from its log too).
set -euo pipefail
export LC_NUMERIC=C  # a '.' in $EPOCHREALTIME, as awk reads numbers
repo=$(cd "$(dirname "$0")/.." && pwd)
script=chart_render.sh
source "$repo/tools/bench/bench_lib.sh"
source "$repo/tools/bench/chart_scenes.sh"

res=128 spps="4 16 64 256 1024" ref_spp=4096 only="" out="$repo/out/chart_render" save=0 replot=0
strategies="bsdf light mis" repeat=1 keep_ref=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --res) res=${2:?}; shift 2 ;;
    --strategies) strategies=${2:?}; shift 2 ;;
    --repeat) repeat=${2:?}; shift 2 ;;
    --spps) spps=${2:?}; shift 2 ;;
    --ref-spp) ref_spp=${2:?}; shift 2 ;;
    --only) only=${2:?}; shift 2 ;;
    --out) out=${2:?}; shift 2 ;;
    --save) save=1; shift ;;
    --replot) replot=1; shift ;;
    --keep-ref) keep_ref=1; shift ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "$script: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
chart_scenes "$res"
bench_require_tools blender oiiotool gnuplot
bench_build render bench_rmse
mkdir -p "$out"
out=$(cd "$out" && pwd)
csv=$out/chart_render.csv
top=${spps##* }
echo "$script: $(nproc) cores; $(uptime)"
# The CSV keeps the rows of scenes this run does not render (so --only adds a scene to a chart run).
kept=""
if [[ $replot -eq 1 ]]; then cp "$csv" "$out/csv.kept"; fi
[[ -n "$only" && -f "$csv" ]] && kept=$(awk -F, -v only=",$only," 'NR > 1 && index(only, "," $1 ",") == 0' "$csv")
echo "scene,renderer,strategy,spp,wall_s,cpu_s,rmse,rel_rmse,render_s,process_wall_s,max_rss_mb,paths_per_s,rays_per_s,load,job_s" > "$csv"
[[ -n "$kept" ]] && echo "$kept" >> "$csv"
if [[ $replot -eq 1 ]]; then mv "$out/csv.kept" "$csv"; fi

# seconds "MM:SS.cc" or "HH:MM:SS.cc" -> seconds
to_seconds() { awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; printf "%.3f", s }' <<< "$1"; }

# run_ours STRATEGY SPP SEED OUT.exr: sets wall cpu rss_mb render_s paths_s rays_s
run_ours() {
  # The wall time from bash's microsecond clock (GNU time's %e truncates to 10 ms, a fifth of a
  # low rung); it includes bash's spawn (~4 ms here) and /usr/bin/time's (a few ms), against ours.
  local start=$EPOCHREALTIME
  # shellcheck disable=SC2086  # $defines: several words
  /usr/bin/time -f "%e %U %S %M" -o time.txt "$bin/render" "$xml" $defines --max-depth "$depth" \
    --sampler sobol --strategy "$1" --spp "$2" --seed "$3" -q --stats -o "$4" > stats.txt
  local end=$EPOCHREALTIME
  read -r wall user sys rss < time.txt
  wall=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.4f", b - a }')
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
  rss_mb=$(awk -v k="$rss" 'BEGIN { printf "%.1f", k / 1024 }')
  render_s=$(awk '$1 == "render_s" { print $2 }' stats.txt)
  paths_s=$(awk '$1 == "paths_per_s" { print $2 }' stats.txt)
  rays_s=$(awk '$1 == "rays_per_s" { print $2 }' stats.txt)
  job_s=$(awk '$1 ~ /^(scene_load_s|bvh_build_s|render_s)$/ { s += $2 } END { printf "%.3f", s }' stats.txt)
}

# run_cycles SPP SEED OUT.exr: the same variables (rays_s n/a); Cycles' own peak memory in cy_peak
run_cycles() {
  # shellcheck disable=SC2086  # $cycles_options: several words
  /usr/bin/time -f "%e %U %S %M" -o time.txt blender -b --factory-startup --python "$repo/$cycles_script" -- \
    --out "$3" --spp "$1" --res "$res" --max-bounces "$((depth - 2))" --seed "$2" $cycles_options > cycles.log 2>&1 ||
    { tail -n 5 cycles.log >&2; echo "$script: Cycles failed on $name" >&2; exit 1; }
  local process_wall user sys rss header
  read -r process_wall user sys rss < time.txt
  cycles_process_wall=$process_wall
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
  rss_mb=$(awk -v k="$rss" 'BEGIN { printf "%.1f", k / 1024 }')
  header=$(oiiotool --info -v "$3")
  wall=$(to_seconds "$(sed -n 's/.*cycles\.ViewLayer\.total_time: "\(.*\)".*/\1/p' <<< "$header")")
  render_s=$(to_seconds "$(sed -n 's/.*cycles\.ViewLayer\.render_time: "\(.*\)".*/\1/p' <<< "$header")")
  paths_s=$(awk -v n="$((pixels * $1))" -v t="$render_s" 'BEGIN { printf "%.4g", n / t }')
  rays_s=n/a
  job_s=$wall
  cy_peak=$(grep -o 'Peak:[0-9.]*M' cycles.log | tr -dc '0-9.M\n' | sort -n | tail -n 1)
}

# median WORDS...: the median of the numbers
median() { printf '%s\n' "$@" | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2) }'; }

pixels=$((res * res))
film=${res}x$res
for entry in "${scenes[@]}"; do
  IFS='|' read -r name xml cycles_script depth defines cycles_options <<< "$entry"
  [[ -n "$only" && ",$only," != *",$name,"* ]] && continue
  work="$out/$name"
  mkdir -p "$work"
  cd "$work"
  if [[ $xml == @torrey ]]; then
    xml=$(chart_torrey_xml "$res" "$work") || { echo "== $name: ../shared is absent: left out"; continue; }
  else
    xml=$repo/$xml
  fi
  if [[ ! -f "$xml" || ! -f "$repo/$cycles_script" ]]; then
    echo "== $name: ${xml#"$repo"/} or $cycles_script is absent: left out"
    continue
  fi
  if [[ $replot -eq 1 ]] && ! grep -q "^$name,ours," "$csv"; then continue; fi
  echo "== $name: $film, Mitsuba max_depth $depth = Cycles max_bounces $((depth - 2)); $(uptime)"
  if [[ $replot -eq 0 ]]; then
    for seed in 1000 2000; do
      if [[ $keep_ref -eq 1 && -f ref$seed.exr ]]; then
        echo "  reference seed $seed: kept (--keep-ref)"
        continue
      fi
      run_ours mis "$ref_spp" "$seed" "ref$seed.exr"
      echo "  reference seed $seed: $ref_spp spp MIS Sobol, ${wall} s wall (load $(load))"
    done
    for spp in $spps; do
      declare -A walls=() cpus=() renders=() processes=() jobs=() loads_at=() rays=() rss=()
      for ((round = 1; round <= repeat; ++round)); do
        for strategy in $strategies cycles; do
          loads_at[$strategy]="${loads_at[$strategy]:-} $(load)"
          if [[ $strategy == cycles ]]; then
            run_cycles "$spp" 1 "cycles_$spp.exr"
            process_wall=$cycles_process_wall
          else
            run_ours "$strategy" "$spp" 1 "ours_${strategy}_$spp.exr"
            process_wall=$wall
          fi
          walls[$strategy]="${walls[$strategy]:-} $wall" cpus[$strategy]="${cpus[$strategy]:-} $cpu"
          renders[$strategy]="${renders[$strategy]:-} $render_s" jobs[$strategy]="${jobs[$strategy]:-} $job_s"
          processes[$strategy]="${processes[$strategy]:-} $process_wall"
          rays[$strategy]=$rays_s rss[$strategy]=$rss_mb
          if [[ $strategy == mis && $spp == "$top" ]]; then ours_stats="$paths_s paths/s, $rays_s rays/s, peak RSS $rss_mb MB"; fi
          if [[ $strategy == cycles && $spp == "$top" ]]; then cycles_stats="$paths_s paths/s (rays: not reported), peak RSS $rss_mb MB (Blender process; Cycles' own peak $cy_peak)"; fi
        done
      done
      for strategy in $strategies cycles; do
        if [[ $strategy == cycles ]]; then img="cycles_$spp.exr" renderer=cycles; else img="ours_${strategy}_$spp.exr" renderer=ours; fi
        # shellcheck disable=SC2086  # lists of numbers
        wall=$(median ${walls[$strategy]}) cpu=$(median ${cpus[$strategy]}) render_s=$(median ${renders[$strategy]})
        # shellcheck disable=SC2086
        job_s=$(median ${jobs[$strategy]}) process_wall=$(median ${processes[$strategy]}) l=$(median ${loads_at[$strategy]})
        paths_s=$(awk -v n="$((pixels * spp))" -v t="$render_s" 'BEGIN { printf "%.4g", n / t }')
        read -r _ rmse _ rel _ _ _ _ _ mean _ ref_mean <<< "$("$bin/bench_rmse" "$img" ref1000.exr ref2000.exr)"
        echo "$name,$renderer,$strategy,$spp,$wall,$cpu,$rmse,$rel,$render_s,$process_wall,${rss[$strategy]},$paths_s,${rays[$strategy]},$l,$job_s" >> "$csv"
        printf "  %-6s %-6s %5s spp  %8s s wall %8s s job %8s s cpu  rmse %-10s rel %-10s load %s (median of %s)\n" \
          "$renderer" "$strategy" "$spp" "$wall" "$job_s" "$cpu" "$rmse" "$rel" "$l" "$repeat"
      done
      unset walls cpus renders processes jobs loads_at rays rss
    done
    run_cycles "$top" 2 "cycles_${top}_seed2.exr"
    read -r _ noise2 _ <<< "$("$bin/bench_rmse" "cycles_${top}_seed2.exr" "cycles_$top.exr")"  # sqrt(MSE(c1, c2))
    read -r _ rmse_top _ _ _ _ _ _ _ mean_c1 _ ref_mean <<< "$("$bin/bench_rmse" "cycles_$top.exr" ref1000.exr ref2000.exr)"
    read -r _ _ _ _ _ _ _ _ _ mean_c2 _ _ <<< "$("$bin/bench_rmse" "cycles_${top}_seed2.exr" ref1000.exr ref2000.exr)"
    read -r _ ref_diff _ <<< "$("$bin/bench_rmse" ref1000.exr ref2000.exr ref2000.exr)"  # sqrt(MSE(r1, r2))
    bias2=$(awk -v r="$rmse_top" -v n="$noise2" 'BEGIN { b = r * r - n * n / 2; print (b > 0 ? b : 0) }')
    echo "$name,meta,cycles_bias2,$top,,,$bias2,,,,,,," >> "$csv"
    awk -v a="$mean_c1" -v b="$mean_c2" -v r="$ref_mean" -v bias2="$bias2" -v n="$noise2" -v rn="$ref_diff" \
      -v s="$ref_spp" -v top="$top" 'BEGIN {
        printf "  reference check: image mean, ours (%s spp MIS Sobol, seed 1000) %.6g; Cycles %s spp (two seeds) %.6g: Cycles / ours %.4f\n", s, r, top, (a + b) / 2, (a + b) / 2 / r
        printf "  reference noise (rms, from its twin): %.3g; Cycles at %s spp: noise %.3g, bias against our reference %.3g (rms)\n", rn / sqrt(2), top, n / sqrt(2), sqrt(bias2) }'
    echo "  ours (MIS, $top spp): $ours_stats"
    echo "  Cycles ($top spp): $cycles_stats"
  fi

  # ---- the chart ----
  loads=$(awk -F, -v n="$name" '$1 == n && $14 != "" { if (min == "" || $14 < min) min = $14; if ($14 > max) max = $14 } END { print min "-" max }' "$csv")
  plot=""
  for series in bsdf light mis cycles; do
    awk -F, -v n="$name" -v s="$series" '$1 == n && $3 == s { print $5, $8, $15 }' "$csv" > "$series.dat"
    [[ -s $series.dat ]] || continue
    case $series in
      cycles) plot+="\"cycles.dat\" using 1:2 with linespoints lw 2 lc rgb \"black\" title \"Cycles 3.4\", "
              plot+="\"cycles.dat\" using (\$1 * 0.5):2 with lines dt 2 lw 2 lc rgb \"black\" title \"target: half Cycles' time\", " ;;
      mis) plot+="\"mis.dat\" using 1:2 with linespoints lw 2 title \"ours --strategy mis\", "
           plot+="\"mis.dat\" using 3:2 with linespoints dt 3 lw 1 lc rgb \"#56b4e9\" title \"ours mis, load + BVH + tracing only\", " ;;
      *) plot+="\"$series.dat\" using 1:2 with linespoints lw 2 title \"ours --strategy $series\", " ;;
    esac
  done
  gnuplot <<EOF
set terminal pngcairo size 760,520 font ",10"
set output "$out/chart_render_$name.png"
set logscale xy
set grid
set key top right
set xlabel "wall time (s): ours the whole render process; Cycles its render job (no Blender start-up)"
set ylabel "relative RMSE against the reference"
set title "$name, $film, spp $spps; reference: ours MIS Sobol 2 x $ref_spp spp\n(RMSE corrected for its noise); load $loads on $(nproc) cores, same run" noenhanced
plot ${plot%, }
EOF
  echo "  chart: ${out#"$repo"/}/chart_render_$name.png; $(uptime)"
done

echo
echo "== equal-RMSE time ratio ours / Cycles (target <= 0.5 at every Cycles rung). 'wall': ours' whole"
echo "   process against Cycles' render job; 'job': ours' load + BVH + tracing against the same; 'proc':"
echo "   both whole processes (Blender's start-up and OBJ import included). 'noise only': against Cycles'"
echo "   RMSE with its bias against our reference removed (the stricter reading). 'cpu': user + system"
echo "   seconds of both whole processes (Blender's start-up included)"
ratios() {  # ratios COLUMN LABEL
  awk -F, -v col="$1" -v label="$2" '
  NR == 1 { next }
  $2 == "meta" { bias2[$1] = $7; next }
  $2 == "ours" { k = $1 SUBSEP $3; n[k]++; t[k, n[k]] = log($col); r[k, n[k]] = log($7); spp[k, n[k]] = $4; strategies[$3] = 1; next }
  $2 == "cycles" { m[$1]++; ct[$1, m[$1]] = $col; cr[$1, m[$1]] = $7; cspp[$1, m[$1]] = $4; scenes[$1] = 1 }
  # ours log-time at log-RMSE lr: interpolation between rungs, else the power law fitted over the
  # rungs of >= 16 spp (all rungs when fewer than two are)
  function ours_time(k, lr,   i, sx, sy, sxx, sxy, c, slope, min_spp) {
    for (i = 1; i < n[k]; ++i)
      if ((r[k, i] - lr) * (r[k, i + 1] - lr) <= 0 && r[k, i] != r[k, i + 1])
        return t[k, i] + (lr - r[k, i]) * (t[k, i + 1] - t[k, i]) / (r[k, i + 1] - r[k, i])
    c = 0
    for (i = 1; i <= n[k]; ++i) c += spp[k, i] >= 16
    min_spp = c >= 2 ? 16 : 0
    sx = sy = sxx = sxy = c = 0
    for (i = 1; i <= n[k]; ++i) if (spp[k, i] >= min_spp) { sx += r[k, i]; sy += t[k, i]; sxx += r[k, i] ^ 2; sxy += r[k, i] * t[k, i]; ++c }
    slope = (c * sxy - sx * sy) / (c * sxx - sx * sx)
    return (sy - slope * sx) / c + slope * lr
  }
  END {
    for (s in scenes) for (st in strategies) {
      k = s SUBSEP st; worst = 0; worst_n = 0; line = ""; line_n = ""
      for (j = 1; j <= m[s]; ++j) {
        q = exp(ours_time(k, log(cr[s, j]))) / ct[s, j]
        e = cr[s, j] ^ 2 - bias2[s]
        qn = e > 0 ? exp(ours_time(k, 0.5 * log(e))) / ct[s, j] : 0
        line = line sprintf(" %s:%.2f", cspp[s, j], q); line_n = line_n sprintf(" %s:%.2f", cspp[s, j], qn)
        if (q > worst) worst = q
        if (qn > worst_n) worst_n = qn
      }
      printf "  %-15s %-5s %-4s             worst %6.2f %s  (at Cycles spp:%s)\n", s, st, label, worst, worst <= 0.5 ? "PASS" : "MISS", line
      printf "  %-15s %-5s %-4s noise only: worst %6.2f %s  (at Cycles spp:%s)\n", s, st, label, worst_n, worst_n <= 0.5 ? "PASS" : "MISS", line_n
    }
  }' "$csv"
}
{ ratios 5 wall; ratios 15 job; ratios 10 proc; ratios 6 cpu; } | sort | tee "$out/ratios.txt"

if [[ $save -eq 1 ]]; then
  cp "$csv" "$out/ratios.txt" "$repo/tools/bench/" 2>/dev/null || true
  mv "$repo/tools/bench/ratios.txt" "$repo/tools/bench/chart_render_ratios.txt"
  cp "$out"/chart_render_*.png "$repo/tools/bench/"
  echo "saved: tools/bench/chart_render.csv, chart_render_ratios.txt, chart_render_*.png"
fi
echo "$script: done; $(uptime)"
