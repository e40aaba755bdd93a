#!/usr/bin/env bash
# The camera-path evaluation of issue 14: aerostab (its defaults: the l1 path
# with lock=auto; and variants: at vid.stab's zoom, without the lock, the
# Gaussian smoother, the Gaussian at vid.stab's zoom)
# against vid.stab on the synth scenes hover, pan, handheld, static-movers,
# large-mover, large-mover-pan, forward, orbit, low-hover and the sample
# (samples/aero_shaky.mp4 with its still and true path). Prints one Markdown
# table per clip: system, residual shake px, zoom, real picture %, output
# motion px (the large-mover figure) and seconds per frame.
# A benchmark: asserts nothing.
#   scripts/path_eval.sh BUILD OUTDIR ['NAME=-p a=b -p c=d;NAME2=...']
# Environment: FRAMES (240), SIZE (640x480), SEED (1, every scene), THREADS
# (2, the measurements), SCENES (the list above, comma-separated). Clips in
# OUTDIR/clips are made once and reused; outputs, logs and the tables
# (path_tables.md, .csv) go to OUTDIR/compare. A variant whose parameter the
# plugin does not know yet is reported missing with aerohost's message.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,16p' "$0" >&2; exit 2; }
BUILD=$(cd "$1" && pwd)
OUT=$2
EXTRA=${3:-}
FRAMES=${FRAMES:-240}
SIZE=${SIZE:-640x480}
SEED=${SEED:-1}
THREADS=${THREADS:-2}
SCENES=${SCENES:-hover,pan,handheld,static-movers,large-mover,large-mover-pan,forward,orbit,low-hover}
cd "$(dirname "$0")/.."
EVAL="$BUILD/eval/aeroeval"
for f in "$EVAL" "$BUILD/host/aerohost" "$BUILD/aerostab.so"; do
  [ -e "$f" ] || { echo "path_eval: no $f (build first)" >&2; exit 1; }
done
mkdir -p "$OUT/clips" "$OUT/sample" "$OUT/compare"
start=$(date +%s)

make_clip() {  # scene
  local s=$1 b="$OUT/clips/$1" extra=()
  case $s in
    forward | orbit | low-hover) extra=(--structure-out "$b.structure.txt") ;;
    large-mover | large-mover-pan) extra=(--world-out "$b.world.png") ;;
  esac
  [ -s "$b.mp4" ] && [ -s "$b.path.csv" ] && return 0
  echo "path_eval: making $s" >&2
  "$EVAL" synth --image samples/aero1.jpg --scene "$s" -o "$b.mp4" --path-out "$b.path.csv" \
    --gt-out "$b.gt.txt" "${extra[@]}" --size "$SIZE" --frames "$FRAMES" --seed "$SEED" --quiet
}
IFS=, read -ra scenes <<<"$SCENES"
for s in "${scenes[@]}"; do make_clip "$s"; done
cp samples/aero_shaky.mp4 "$OUT/sample/aero_shaky.mp4"
cp samples/aero1.jpg "$OUT/sample/aero_shaky.still.jpg"
cp samples/aero_shaky_path.csv "$OUT/sample/aero_shaky.path.csv"

# aerostab itself runs with its defaults (smoother=l1, lock=auto).
variants='vz=-p zoom={vidstab_zoom};nolock=-p lock=off;gauss=-p smoother=gaussian'
variants+=';gauss_vz=-p smoother=gaussian -p zoom={vidstab_zoom}'
[ -z "$EXTRA" ] || variants+=";$EXTRA"
# The scenes asked for, one file each (OUTDIR/clips may hold others from an earlier run).
clips=
for s in "${scenes[@]}"; do clips+="${clips:+,}$OUT/clips/$s.mp4"; done
"$EVAL" compare --out "$OUT/compare" --clips "${clips:+$clips,}$OUT/sample/aero_shaky.mp4" \
  --systems original,aerostab,vidstab --variants "$variants" --measures shake --threads "$THREADS" \
  --aerohost "$BUILD/host/aerohost" --plugin "$BUILD/aerostab.so" --quiet
cat "$OUT/compare/path_tables.md"
echo
echo "path_eval: $(( $(date +%s) - start )) s (${#scenes[@]} scenes + the sample, $FRAMES frames, $SIZE, seed $SEED)"
