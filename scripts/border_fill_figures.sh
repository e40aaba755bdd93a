#!/usr/bin/env bash
# Figures of border=fill (docs/border_fill.md): on the aeroeval synth scenes
# hover, pan and handheld (640x480, 240 frames, samples/aero1.jpg), the
# photometric validity (aeroeval shake --validity, the clip's objects in the
# truth) of the input, border=crop (automatic zoom), border=black at zoom 1
# and border=fill at zoom 1; the residual shake of crop and fill; pass 2's
# wall time and peak RSS (GNU time) of crop and fill; and, with FILL_1080=1,
# pass 2's peak RSS and time at 1080p. Prints markdown tables; asserts nothing.
#
#   scripts/border_fill_figures.sh [BUILD_DIR] [WORK_DIR]
#
# Environment: FILL_FRAMES=240, FILL_SCENES="hover pan handheld", FILL_1080=1
# (also a 1920x1080 pan clip of 120 frames), FILL_STRIPS=1 (PNG strips of
# frame FILL_STRIP_FRAME=5: crop | black | fill, into WORK_DIR/strip_SCENE.png).
set -euo pipefail
B=${1:-build}
W=${2:-$(mktemp -d)}
mkdir -p "$W"
ROOT=$(cd "$(dirname "$0")/.." && pwd)
STILL=$ROOT/samples/aero1.jpg
FRAMES=${FILL_FRAMES:-240}
SCENES=${FILL_SCENES:-hover pan handheld}
HOST="$B/host/aerohost -q -f $B/aerostab.so"
EVAL=$B/eval/aeroeval

timed() {  # timed OUT_PREFIX CMD...: wall seconds and peak RSS (KB) into OUT_PREFIX.time
    local out=$1
    shift
    /usr/bin/time -f "%e %M" -o "$out.time" "$@"
}

validity() {  # validity VIDEO SCENE [MASK]: "valid shake"
    local args=(--image "$STILL" --validity --synth "--scene $2 --frames $FRAMES" --threads 2 --json -)
    [ -n "${3:-}" ] && args+=(--mask "$3")
    "$EVAL" shake "$1" "${args[@]}" 2>/dev/null |
        python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.4f %.3f %s" % (j["photometric_valid"], j["shake_px"], j.get("filled_valid", "-")))'
}

echo "| scene | validity input | crop | black@zoom1 | fill@zoom1 | filled px valid | shake crop | shake fill | pass 2 crop s | pass 2 fill s | ratio |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for s in $SCENES; do
    c=$W/$s
    [ -f "$c.mp4" ] || "$EVAL" synth --scene "$s" --image "$STILL" -o "$c.mp4" --frames "$FRAMES" --quiet
    $HOST "$c.mp4" --pass 1 --log "$c.log"
    timed "$c.crop" $HOST "$c.mp4" --pass 2 --log "$c.log" -o "$c.crop.mp4" -p border=crop
    $HOST "$c.mp4" --pass 2 --log "$c.log" -o "$c.black.mp4" -p border=black -p zoom=1
    timed "$c.fill" $HOST "$c.mp4" --pass 2 --log "$c.log" -o "$c.fill.mp4" -p border=fill -p zoom=1 --mask "$c.fill.mask"
    read -r vi _ _ < <(validity "$c.mp4" "$s")
    read -r vc sc _ < <(validity "$c.crop.mp4" "$s")
    read -r vb _ _ < <(validity "$c.black.mp4" "$s")
    read -r vf sf ff < <(validity "$c.fill.mp4" "$s" "$c.fill.mask")
    read -r tc _ < "$c.crop.time"
    read -r tf _ < "$c.fill.time"
    ratio=$(python3 -c "print('%.2f' % ($tf / $tc))")
    echo "| $s | $vi | $vc | $vb | $vf | $ff | $sc | $sf | $tc | $tf | $ratio |"
    if [ "${FILL_STRIPS:-0}" = 1 ]; then
        f=${FILL_STRIP_FRAME:-5}
        for m in crop black fill; do
            ffmpeg -v error -y -i "$c.$m.mp4" -vf "select=eq(n\\,$f),scale=320:-1" -frames:v 1 "$c.$m.png"
        done
        ffmpeg -v error -y -i "$c.crop.png" -i "$c.black.png" -i "$c.fill.png" -filter_complex hstack=inputs=3 \
            "$W/strip_$s.png"
    fi
done

if [ "${FILL_1080:-0}" = 1 ]; then
    c=$W/pan1080
    [ -f "$c.mp4" ] || "$EVAL" synth --scene pan --size 1920x1080 --image "$STILL" -o "$c.mp4" --frames 120 --quiet
    $HOST "$c.mp4" --pass 1 --log "$c.log"
    timed "$c.crop" $HOST "$c.mp4" --pass 2 --log "$c.log" -o "$c.crop.mp4" -p border=crop
    timed "$c.fill" $HOST "$c.mp4" --pass 2 --log "$c.log" -o "$c.fill.mp4" -p border=fill -p zoom=1
    read -r tc rc < "$c.crop.time"
    read -r tf rf < "$c.fill.time"
    echo
    echo "| 1080p pan, 120 frames, pass 2 | wall s | peak RSS MB |"
    echo "|---|---|---|"
    echo "| border=crop | $tc | $((rc / 1024)) |"
    echo "| border=fill zoom=1 (fill_window 10) | $tf | $((rf / 1024)) |"
fi
