#!/usr/bin/env bash
# Long-run memory benchmark: a generated shaky 1080p clip of MINUTES minutes
# (default 10) is stabilized by aerohost (both passes, default parameters, so detection on), and the
# peak resident memory is read off /usr/bin/time -v. A 1-minute clip is run
# first, so the two peaks show whether memory grows with length.
#   scripts/longrun.sh [BUILD_DIR] [MINUTES]
# Prints figures; asserts nothing but exit codes and frame counts (too long for CI).
set -euo pipefail
BUILD=${1:-build}
MINUTES=${2:-10}
cd "$(dirname "$0")/.."
T=${LONGRUN_DIR:-$(mktemp -d)}
[ -n "${LONGRUN_DIR:-}" ] || trap 'rm -rf "$T"' EXIT
mkdir -p "$T"
TIME=/usr/bin/time
[ -x "$TIME" ] || { echo "longrun: needs GNU time (apt-get install time)" >&2; exit 1; }

# A shaky pan over the Songdo still, upscaled so the 1080p window has room to
# move: hand-held-like shake (sum of sines) on top of a slow drift.
make_clip() {  # seconds out
  ffmpeg -v error -y -loop 1 -framerate 30 -i samples/songdo_00003_1080p.jpg -t "$1" \
    -vf "scale=2304:1296,crop=1920:1080:x='192+120*sin(t/20)+9*sin(t*7.1)+5*sin(t*13.3)':y='108+60*sin(t/31)+7*sin(t*8.3)+4*sin(t*11.9)',format=yuv420p" \
    -c:v libx264 -preset ultrafast -crf 20 "$2"
}

frames_of() {
  ffprobe -v error -count_packets -select_streams v:0 -show_entries stream=nb_read_packets -of csv=p=0 "$1"
}

run() {  # label clip
  local clip=$2 out="$T/$1.stab.mp4" log="$T/$1.log"
  $TIME -v "$BUILD/host/aerohost" -f "$BUILD/aerostab.so" "$clip" -o "$out" --log "$log" \
    --preset ultrafast -q 2>"$T/$1.time"
  local rss wall nin nout
  rss=$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$T/$1.time")
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$T/$1.time")
  nin=$(frames_of "$clip")
  nout=$(frames_of "$out")
  [ "$nin" = "$nout" ] || { echo "longrun: $1: $nin frames in, $nout out" >&2; exit 1; }
  printf '| %s | %s | %s | %.0f MB |\n' "$1" "$nin" "$wall" "$(awk -v k="$rss" 'BEGIN{print k/1024}')"
}

# With LONGRUN_DIR, clips made by an earlier run are reused.
[ -s "$T/1min.mp4" ] || make_clip 60 "$T/1min.mp4"
[ -s "$T/${MINUTES}min.mp4" ] || make_clip $((MINUTES * 60)) "$T/${MINUTES}min.mp4"
echo "1920x1080 30 fps, $(nproc) cores; aerohost both passes, defaults (detection on), x264 ultrafast"
printf '\n| clip | frames | wall (h:mm:ss) | peak RSS |\n|---|---|---|---|\n'
run 1min "$T/1min.mp4"
run "${MINUTES}min" "$T/${MINUTES}min.mp4"
