#!/usr/bin/env bash
# Speed and memory benchmark (`make bench`): aerohost against a bare x264
# transcode and ffmpeg's vid.stab on generated shaky clips at 480p, 720p and
# 1080p over a flat scene, and at 720p over a scene with depth; then the
# per-stage breakdown (aerohost --stats) and the core micro-benchmarks
# (build/bench/core_bench). Prints markdown tables; asserts nothing.
#
#   scripts/bench_speed.sh [BUILD_DIR]          (make bench: BUILD_DIR = build)
#
# Environment:
#   BENCH_FRAMES=300   frames per clip
#   BENCH_RUNS=3       runs of each timed command (medians, min-max)
#   BENCH_SET=480p,720p,depth720p,1080p   which clips (any subset, in that order)
#   BENCH_DIR=DIR      keep the generated clips (and outputs) in DIR and reuse the
#                      clips on the next run; default: a temporary dir, removed
#   BENCH_SHAKE=some   residual shake of the outputs: some (480p and depth720p),
#                      all, none (the still registration costs ~90 s per 1080p video)
#   BENCH_MIN_TIME=0.1 core_bench --benchmark_min_time (seconds)
#   BENCH_LONG=1       also the memory check: peak RSS of pass 1 and pass 2 on a
#                      1-minute and a 10-minute 1080p clip (the 1080p clip looped with
#                      ffmpeg -stream_loop; pass 2 with x264 BENCH_LONG_PRESET, default
#                      ultrafast; BENCH_LONG_MINUTES="1 10" the lengths). Adds about an hour.
#
# Clips: `aeroeval synth --image samples/aero1.jpg --scene pan` (flat: a pan with
# shake, 10 moving vehicles, 6 people, 6 parked) at 854x480, 1280x720, 1920x1080,
# and `--scene forward` (a town with depth under an oblique camera) at 1280x720,
# seed 1, all H.264 yuv420p as aeroeval writes them (re-encoded only if not).
#
# Timed, BENCH_RUNS times each, one command at a time, with GNU time (wall, CPU
# user+sys, peak RSS) and nothing else:
#   transcode     ffmpeg -i CLIP -an -c:v libx264 -preset medium -crf 18 (ffmpeg's default threads)
#   pass 1 / 2    aerohost --pass 1 --log L, then --pass 2 --log L -o OUT (defaults:
#                 x264 medium, crf 18; detect=integrated is the default, so pass 1 is the
#                 run with detection on; if the default ever changes, pass 1 with
#                 -p detect=integrated is timed apart); total = pass 1 + pass 2
#   --stream      aerohost --stream -o OUT, only when aerohost --help lists it
#   vid.stab      ffmpeg -vf vidstabdetect, then -vf vidstabtransform + the same x264 settings
# then once more aerohost (both passes in one process) with --stats, whose
# `[stats] pass=P stage=S frames=N ms_per_frame=X` lines on stderr make the
# per-stage table (skipped with a note when aerohost has no --stats).
#
# Duration with the defaults on the 2-core machine: the commands take about 1300
# CPU seconds (3 runs x 4 clips x 300 frames; the ideal on 2 cores is 11 minutes),
# plus clip generation (the depth clip is ray-cast: ~90 s of one core, made while
# the flat ones are), the --stats runs, ~2 minutes of shake and core_bench: about
# 15-17 minutes when the machine is quiet; 34 minutes were measured with the load
# average at 9-13 from other work. BENCH_FRAMES=150 or BENCH_RUNS=1 brings it
# under 10 minutes. Figures from a busy machine are noisy: the load average is
# printed before and after, and the CPU seconds vary less than the walls.
set -euo pipefail
BUILD=${1:-build}
cd "$(dirname "$0")/.."
BUILD=$(cd "$BUILD" && pwd)
FRAMES=${BENCH_FRAMES:-300}
RUNS=${BENCH_RUNS:-3}
SET=${BENCH_SET:-480p,720p,depth720p,1080p}
SHAKE=${BENCH_SHAKE:-some}
MIN_TIME=${BENCH_MIN_TIME:-0.1}
LONG=${BENCH_LONG:-0}
LONG_PRESET=${BENCH_LONG_PRESET:-ultrafast}
LONG_MINUTES=${BENCH_LONG_MINUTES:-1 10}
STILL=samples/aero1.jpg
TIME=/usr/bin/time
AEROHOST="$BUILD/host/aerohost"
PLUGIN="$BUILD/aerostab.so"
AEROEVAL="$BUILD/eval/aeroeval"
X264=(-c:v libx264 -preset medium -crf 18)

for tool in "$AEROHOST" "$PLUGIN" "$AEROEVAL"; do
  [ -e "$tool" ] || { echo "bench: $tool missing: build first (make build)" >&2; exit 1; }
done
"$TIME" -f %M true 2>/dev/null || { echo "bench: needs GNU time at $TIME (apt-get install time; scripts/install-deps.sh)" >&2; exit 1; }
command -v ffmpeg >/dev/null || { echo "bench: needs ffmpeg" >&2; exit 1; }

if [ -n "${BENCH_DIR:-}" ]; then
  T=$BENCH_DIR
  mkdir -p "$T"
else
  T=$(mktemp -d)
  trap 'rm -rf "$T"' EXIT
fi
mkdir -p "$T/clips" "$T/out"
TIMES="$T/times.txt"  # clip system run wall cpu rss_kb
: >"$TIMES"
STATS="$T/stats.txt"  # clip pass stage frames ms_per_frame
: >"$STATS"
rm -f "$T/nostats"
start=$(date +%s)
note() { echo "bench: $*" >&2; }
load() { cut -d' ' -f1-3 /proc/loadavg; }

AH=("$AEROHOST" -f "$PLUGIN")
detect_default=$("${AH[@]}" --list-params 2>/dev/null | awk '$1 == "detect" {print $3}')
help=$("$AEROHOST" --help 2>&1 || true)
has_stream=0
grep -q -- '--stream' <<<"$help" && has_stream=1
# Pass 1 with detection on: the default pass 1 when detect=integrated is the default.
p1det=0
[ -n "$detect_default" ] && [ "$detect_default" != "integrated" ] && p1det=1

# ---------------------------------------------------------------- clips
declare -A SIZE=([480p]=854x480 [720p]=1280x720 [1080p]=1920x1080 [depth720p]=1280x720)
declare -A SCENE=([480p]=pan [720p]=pan [1080p]=pan [depth720p]=forward)
declare -A LABEL=([480p]="480p flat" [720p]="720p flat" [1080p]="1080p flat" [depth720p]="720p depth")
CLIPS=()
for c in 480p 720p depth720p 1080p; do
  [[ ",$SET," == *",$c,"* ]] && CLIPS+=("$c")
done
[ ${#CLIPS[@]} -gt 0 ] || { echo "bench: BENCH_SET=$SET names no clip (480p,720p,depth720p,1080p)" >&2; exit 2; }
clip_of() { echo "$T/clips/$1_f${FRAMES}.mp4"; }

gen() {  # name
  local f; f=$(clip_of "$1")
  [ -s "$f" ] && return 0
  "$AEROEVAL" synth --image "$STILL" --scene "${SCENE[$1]}" --size "${SIZE[$1]}" --frames "$FRAMES" \
    --seed 1 --quiet -o "$f.tmp.mp4"
  # Every run must decode the same plain H.264 yuv420p: re-encode anything else.
  local fmt
  fmt=$(ffprobe -v error -select_streams v:0 -show_entries stream=codec_name,pix_fmt -of csv=p=0 "$f.tmp.mp4")
  if [ "$fmt" != "h264,yuv420p" ]; then
    note "$1: aeroeval wrote $fmt, re-encoding to H.264 yuv420p"
    ffmpeg -nostdin -v error -y -i "$f.tmp.mp4" -an -pix_fmt yuv420p "${X264[@]}" "$f.re.mp4"
    mv "$f.re.mp4" "$f.tmp.mp4"
  fi
  mv "$f.tmp.mp4" "$f"
}

note "generating ${#CLIPS[@]} clips of $FRAMES frames in $T/clips (two at a time)"
g0=$(date +%s)
pids=()
for c in "${CLIPS[@]}"; do  # the depth clip (the longest) in the background, the rest one by one
  if [ "$c" = depth720p ]; then gen "$c" & pids+=($!); fi
done
for c in "${CLIPS[@]}"; do
  [ "$c" = depth720p ] || gen "$c"
done
for p in "${pids[@]}"; do wait "$p"; done
gen_secs=$(( $(date +%s) - g0 ))
declare -A NF
for c in "${CLIPS[@]}"; do
  NF[$c]=$(ffprobe -v error -count_packets -select_streams v:0 -show_entries stream=nb_read_packets -of csv=p=0 "$(clip_of "$c")")
done

# ---------------------------------------------------------------- timed runs
# tm CLIP SYSTEM RUN CMD...: one timed command; a failure is recorded, not fatal.
tm() {
  local clip=$1 sys=$2 run=$3
  shift 3
  if "$TIME" -f '%e %U %S %M' -o "$T/time.out" "$@" >"$T/cmd.out" 2>"$T/cmd.err"; then
    awk -v c="$clip" -v s="$sys" -v r="$run" 'END {printf "%s %s %s %s %.2f %s\n", c, s, r, $1, $2 + $3, $4}' \
      "$T/time.out" >>"$TIMES"
  else
    note "$clip: $sys failed: $*"
    tail -n 3 "$T/cmd.err" >&2
    echo "$clip $sys $run FAIL FAIL FAIL" >>"$TIMES"
    return 1
  fi
}
# sum CLIP RUN NAME A B: a derived row NAME = A + B (wall, CPU; RSS = the larger).
sum() {
  awk -v c="$1" -v r="$2" -v n="$3" -v a="$4" -v b="$5" '
    $1 == c && $3 == r && ($2 == a || $2 == b) { k++; if ($4 == "FAIL") bad = 1; w += $4; u += $5; if ($6 > m) m = $6 }
    END { if (k == 2 && !bad) printf "%s %s %s %.2f %.2f %s\n", c, n, r, w, u, m }' "$TIMES" >>"$TIMES.new"
  cat "$TIMES.new" >>"$TIMES"
  rm -f "$TIMES.new"
}

load_before=$(load)
note "load average before: $load_before; $RUNS runs per command"
for c in "${CLIPS[@]}"; do
  in=$(clip_of "$c")
  o="$T/out/$c"
  for r in $(seq 1 "$RUNS"); do
    note "$c run $r/$RUNS"
    tm "$c" transcode "$r" ffmpeg -nostdin -v error -y -i "$in" -an "${X264[@]}" "$o.x264.mp4" || true
    tm "$c" p1 "$r" "${AH[@]}" "$in" -q --pass 1 --log "$o.log" || true
    tm "$c" p2 "$r" "${AH[@]}" "$in" -q --pass 2 --log "$o.log" -o "$o.aerostab.mp4" || true
    sum "$c" "$r" total p1 p2
    if [ $p1det = 1 ]; then
      tm "$c" p1det "$r" "${AH[@]}" "$in" -q --pass 1 --log "$o.det.log" -p detect=integrated || true
    fi
    if [ $has_stream = 1 ]; then
      tm "$c" stream "$r" "${AH[@]}" "$in" -q --stream -o "$o.stream.mp4" || true
    fi
    tm "$c" vsd "$r" ffmpeg -nostdin -v error -y -i "$in" -an -vf vidstabdetect=result="$o.trf" -f null - || true
    tm "$c" vst "$r" ffmpeg -nostdin -v error -y -i "$in" -an -vf vidstabtransform=input="$o.trf" "${X264[@]}" \
      "$o.vidstab.mp4" || true
    sum "$c" "$r" vidstab vsd vst
  done
  # Once more, both passes in one process, with the per-stage figures.
  note "$c: aerohost --stats"
  if "$TIME" -f '%e %U %S %M' -o "$T/time.out" "${AH[@]}" "$in" --stats --log "$o.stats.log" -o "$o.stats.mp4" \
      >"$T/cmd.out" 2>"$o.stats.err"; then
    awk -v c="$c" 'END {printf "%s both 1 %s %.2f %s\n", c, $1, $2 + $3, $4}' "$T/time.out" >>"$TIMES"
    tr '\r' '\n' <"$o.stats.err" |
      awk -v c="$c" '/^\[stats\] pass=[12] stage=[^ ]+ frames=[0-9]+ ms_per_frame=[0-9.]+$/ {
          split($2, p, "="); split($3, s, "="); split($4, f, "="); split($5, m, "=");
          print c, p[2], s[2], f[2], m[2] }' >>"$STATS"
  else
    rc=$?
    if [ $rc = 2 ] && grep -q -- '--stats' "$o.stats.err"; then
      echo nostats >"$T/nostats"
    else
      note "$c: aerohost --stats failed (exit $rc)"
      tail -n 3 "$o.stats.err" >&2
    fi
  fi
done
load_after=$(load)

# ---------------------------------------------------------------- figures
# figure CLIP SYSTEM FIELD(4 wall, 5 cpu, 6 rss) WHAT(med|min|max|n)
figure() {
  awk -v c="$1" -v s="$2" -v f="$3" -v w="$4" '
    $1 == c && $2 == s && $f != "FAIL" { v[++n] = $f + 0 }
    END {
      if (w == "n") { print n + 0; exit }
      if (n == 0) { print "-"; exit }
      for (i = 2; i <= n; i++) { x = v[i]; for (j = i - 1; j >= 1 && v[j] > x; j--) v[j + 1] = v[j]; v[j + 1] = x }
      if (w == "min") print v[1]; else if (w == "max") print v[n];
      else if (n % 2) print v[(n + 1) / 2]; else print (v[n / 2] + v[n / 2 + 1]) / 2 }' "$TIMES"
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "-" || b == "-" || b == 0) print "-"; else printf "%.2f", a / b }'; }
fps() { awk -v n="$1" -v t="$2" 'BEGIN { if (t == "-" || t == 0) print "-"; else printf "%.1f", n / t }'; }
mb() { awk -v k="$1" 'BEGIN { if (k == "-") print "-"; else printf "%.0f", k / 1024 }'; }
cell() {  # median (min-max) of the wall times
  local m; m=$(figure "$1" "$2" 4 med)
  if [ "$m" = - ]; then  # no figure: failed runs, or a run that did not take place
    if grep -q "^$1 $2 .* FAIL" "$TIMES"; then echo failed; else echo -; fi
    return
  fi
  if [ "$(figure "$1" "$2" 4 n)" -gt 1 ]; then
    printf '%.2f (%.2f-%.2f)' "$m" "$(figure "$1" "$2" 4 min)" "$(figure "$1" "$2" 4 max)"
  else
    printf '%.2f' "$m"
  fi
}
header() {  # title of the first column
  printf '\n| %s |' "$1"
  for c in "${CLIPS[@]}"; do printf ' %s |' "${LABEL[$c]} (${SIZE[$c]})"; done
  printf '\n|---|'
  for c in "${CLIPS[@]}"; do printf -- '---|'; done
  printf '\n'
}

wallrow() {  # label system
  printf '| %s |' "$1"
  for c in "${CLIPS[@]}"; do printf ' %s |' "$(cell "$c" "$2")"; done
  printf '\n'
}
statrow() {  # label system field(5 cpu, 6 rss) fmt-function
  printf '| %s |' "$1"
  for c in "${CLIPS[@]}"; do printf ' %s |' "$($4 "$(figure "$c" "$2" "$3" "$5")")"; done
  printf '\n'
}
plain() { awk -v x="$1" 'BEGIN { if (x == "-") print x; else printf "%.1f", x }'; }
ratiorow() {  # label system-a system-b
  printf '| %s |' "$1"
  for c in "${CLIPS[@]}"; do printf ' %s |' "$(ratio "$(figure "$c" "$2" 4 med)" "$(figure "$c" "$3" 4 med)")"; done
  printf '\n'
}
fpsrow() {  # label system
  printf '| %s |' "$1"
  for c in "${CLIPS[@]}"; do printf ' %s |' "$(fps "${NF[$c]}" "$(figure "$c" "$2" 4 med)")"; done
  printf '\n'
}
have() { [ "$(figure "${CLIPS[0]}" "$1" 4 n)" -gt 0 ]; }
P1=p1
[ $p1det = 1 ] && P1=p1det

echo "# aerostab speed benchmark"
echo
echo "$(date -u '+%Y-%m-%d %H:%M UTC'); commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'); $(nproc) cores;" \
  "$RUNS runs per command, $FRAMES frames per clip; clips generated in ${gen_secs} s."
echo "Load average (1, 5, 15 min) before the timed runs: $load_before; after: $load_after" \
  "(above ~0.5 other work shares the cores and the figures are noisy)."
echo "x264 everywhere: -preset medium -crf 18, default threads. aerohost defaults; detect=${detect_default:-?}" \
  "by default, so pass 1 is the analysis with detection on$( [ $p1det = 1 ] && echo ' (here timed apart: p1det)')."

echo
echo "## Wall time, seconds: median (min-max) of $RUNS runs"
header run
wallrow "bare transcode (ffmpeg, x264)" transcode
wallrow "aerohost pass 1 (analysis)" p1
[ $p1det = 1 ] && wallrow "aerohost pass 1, -p detect=integrated" p1det
wallrow "aerohost pass 2 (render + x264)" p2
wallrow "**aerohost total (pass 1 + pass 2)**" total
wallrow "aerohost both passes in one process (the --stats run, 1 run; - without --stats)" both
have stream && wallrow "aerohost --stream" stream
wallrow "vid.stab detect" vsd
wallrow "vid.stab transform + x264" vst
wallrow "**vid.stab total**" vidstab

echo
echo "## CPU seconds (user + sys), median"
header run
statrow "bare transcode" transcode 5 plain med
statrow "aerohost pass 1" p1 5 plain med
[ $p1det = 1 ] && statrow "aerohost pass 1, detect=integrated" p1det 5 plain med
statrow "aerohost pass 2" p2 5 plain med
statrow "aerohost total" total 5 plain med
have stream && statrow "aerohost --stream" stream 5 plain med
statrow "vid.stab detect" vsd 5 plain med
statrow "vid.stab transform" vst 5 plain med

echo
echo "## Ratios and frame rates (medians)"
header "figure (target)"
ratiorow "aerohost total / bare transcode (<= 1.15 at 720p, 1080p)" total transcode
have stream && ratiorow "aerohost --stream / bare transcode" stream transcode
ratiorow "aerohost total / vid.stab total" total vidstab
fpsrow "pass 1 with detection, frames/s (>= 60 at 1080p)" "$P1"
fpsrow "vidstabdetect, frames/s" vsd
ratiorow "pass 1 speed / vidstabdetect speed (>= 3)" vsd "$P1"
fpsrow "pass 2, frames/s" p2
fpsrow "bare transcode, frames/s" transcode

echo
echo "## Peak RSS, MB (largest of the runs)"
header process
statrow "aerohost pass 1" p1 6 mb max
[ $p1det = 1 ] && statrow "aerohost pass 1, detect=integrated" p1det 6 mb max
statrow "aerohost pass 2" p2 6 mb max
statrow "aerohost both passes (--stats run)" both 6 mb max
have stream && statrow "aerohost --stream" stream 6 mb max
statrow "bare transcode (ffmpeg)" transcode 6 mb max
statrow "vid.stab detect (ffmpeg)" vsd 6 mb max
statrow "vid.stab transform (ffmpeg)" vst 6 mb max

# ---------------------------------------------------------------- shake
if [ "$SHAKE" != none ]; then
  echo
  echo "## Residual shake of the outputs (aeroeval shake; the last run's outputs)"
  echo
  echo "Flat clips: each frame registered to the still (px, zoom = mean scale against the input's)."
  echo "Depth clip: frame-to-frame 'jitter' (no still to register to: the town is not flat); no zoom figure."
  echo
  echo "| clip | input | aerostab | vid.stab | aerostab zoom | vid.stab zoom |"
  echo "|---|---|---|---|---|---|"
  for c in "${CLIPS[@]}"; do
    [ "$SHAKE" = all ] || [ "$c" = 480p ] || [ "$c" = depth720p ] || continue
    args=()
    [ "${SCENE[$c]}" = forward ] || args=(--image "$STILL")
    note "$c: residual shake"
    declare -A SH=() ZM=()
    for v in in aerostab vidstab; do
      f="$T/out/$c.$v.mp4"
      [ $v = in ] && f=$(clip_of "$c")
      if [ -s "$f" ] && j=$("$AEROEVAL" shake "$f" "${args[@]}" --json - 2>/dev/null | tr -d '\n'); then
        SH[$v]=$(sed -E 's/.*"shake_px": *([-0-9.e]+).*/\1/' <<<"$j" | awk '{printf "%.3f", $1}')
        ZM[$v]=$(sed -E 's/.*"mean_scale": *([-0-9.e]+).*/\1/' <<<"$j")
      else
        SH[$v]=failed ZM[$v]=-
      fi
    done
    zoom() {
      if [ ${#args[@]} -eq 0 ] || [ "${ZM[$1]}" = - ] || [ "${ZM[in]}" = - ]; then echo -; return; fi
      awk -v z="${ZM[$1]}" -v r="${ZM[in]}" 'BEGIN { printf "%+.2f%%", 100 * (z / r - 1) }'
    }
    printf '| %s | %s | %s | %s | %s | %s |\n' "${LABEL[$c]}" "${SH[in]}" "${SH[aerostab]}" "${SH[vidstab]}" \
      "$(zoom aerostab)" "$(zoom vidstab)"
  done
fi

# ---------------------------------------------------------------- per stage
echo
echo "## Per-stage breakdown, ms per frame (aerohost --stats, both passes, 1 run)"
if [ -e "$T/nostats" ]; then
  echo
  echo "per-stage breakdown: aerohost has no --stats"
elif [ ! -s "$STATS" ]; then
  echo
  echo "per-stage breakdown: aerohost --stats printed no [stats] lines"
else
  header "pass / stage"
  awk '!seen[$2 " " $3]++ {print $2, $3}' "$STATS" | while read -r pass stage; do
    printf '| %s %s |' "$pass" "$stage"
    for c in "${CLIPS[@]}"; do
      printf ' %s |' "$(awk -v c="$c" -v p="$pass" -v s="$stage" '$1 == c && $2 == p && $3 == s {v = $5} END {print v == "" ? "-" : v}' "$STATS")"
    done
    printf '\n'
  done
fi

# ---------------------------------------------------------------- core_bench
echo
echo "## Core stages (build/bench/core_bench, --benchmark_min_time=$MIN_TIME)"
echo
if [ -x "$BUILD/bench/core_bench" ]; then
  note "core_bench"
  echo "Time = wall per call (OpenCV's own threads included), CPU = the calling thread's; argument = source"
  echo "frame height (analysis at 480 px wide) or point count; items_per_second = calls (frames) per second."
  echo
  echo '```'
  "$BUILD/bench/core_bench" --benchmark_min_time="$MIN_TIME" --benchmark_color=false 2>/dev/null |
    sed -n '/^---/,$p' || echo "core_bench failed"
  echo '```'
else
  echo "core_bench not built (Google Benchmark not found: apt-get install libbenchmark-dev, then rebuild)"
fi

# ---------------------------------------------------------------- long clips
if [ "$LONG" = 1 ]; then
  base=$(clip_of 1080p)
  [ -s "$base" ] || gen 1080p
  echo
  echo "## Memory on long 1080p clips (the 1080p clip looped; pass 2 with x264 -preset $LONG_PRESET)"
  echo
  echo "| clip | frames | pass 1 wall (s) | pass 1 peak RSS (MB) | pass 2 wall (s) | pass 2 peak RSS (MB) |"
  echo "|---|---|---|---|---|---|"
  for min in $LONG_MINUTES; do
    f="$T/clips/long_${min}min_f${FRAMES}.mp4"
    if [ ! -s "$f" ]; then
      note "making the ${min}-minute clip"
      # A jump back every BENCH_FRAMES frames (a cut for the analysis); cheap: no re-encode.
      ffmpeg -nostdin -v error -y -stream_loop -1 -i "$base" -t "$(awk -v m="$min" 'BEGIN {print m * 60}')" \
        -an -c copy "$f"
    fi
    n=$(ffprobe -v error -count_packets -select_streams v:0 -show_entries stream=nb_read_packets -of csv=p=0 "$f")
    note "${min}-minute clip: pass 1"
    tm "long${min}" p1 1 "${AH[@]}" "$f" -q --pass 1 --log "$T/out/long$min.log" || true
    note "${min}-minute clip: pass 2"
    tm "long${min}" p2 1 "${AH[@]}" "$f" -q --pass 2 --log "$T/out/long$min.log" --preset "$LONG_PRESET" \
      -o "$T/out/long$min.mp4" || true
    rm -f "$T/out/long$min.mp4"
    printf '| %s min | %s | %s | %s | %s | %s |\n' "$min" "$n" "$(figure "long$min" p1 4 med)" \
      "$(mb "$(figure "long$min" p1 6 max)")" "$(figure "long$min" p2 4 med)" "$(mb "$(figure "long$min" p2 6 max)")"
  done
fi

echo
echo "Harness wall time: $(( $(date +%s) - start )) s."
