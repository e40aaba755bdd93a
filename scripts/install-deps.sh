#!/usr/bin/env bash
# Installs the Debian 12 packages aerostab needs to build, test and run its
# baselines. Idempotent: does nothing when everything is present. Needs root
# (or sudo); otherwise prints the exact command to run and fails.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libopencv-dev libeigen3-dev
  libavformat-dev libavcodec-dev libswscale-dev libavutil-dev
  libgtest-dev
  coinor-libclp-dev  # the L1 camera path (core/src/l1_path.cpp): COIN-OR Clp, the LP solver
  libbenchmark-dev  # bench/core_bench (optional target, built when found; make bench runs it)
  ffmpeg            # test clips and the vid.stab / deshake baselines
  libopencv-videostab-dev  # aeroeval videostab: the OpenCV baseline (libopencv-dev pulls it in too)
  gnuplot-nox       # aeroeval compare: the per-frame PSNR plot (PNG)
  time              # scripts/longrun.sh, scripts/bench_speed.sh: wall time and peak memory (GNU /usr/bin/time)
  clang libclang-rt-14-dev  # make fuzz: clang and its libFuzzer runtime
  # frei0r filter (plugin/src/frei0r_adapter.cpp) and its tests in real hosts:
  frei0r-plugins-dev               # frei0r.h
  melt                             # MLT's CLI (the engine of Kdenlive and Shotcut)
  gstreamer1.0-tools               # gst-launch-1.0, gst-inspect-1.0
  gstreamer1.0-plugins-bad         # GStreamer's frei0r elements (frei0r-filter-*)
  gstreamer1.0-plugins-base        # decodebin, videoconvert
  gstreamer1.0-plugins-good        # qtdemux (mp4), y4menc
  gstreamer1.0-libav               # avdec_h264
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
cmd=(apt-get install -y --no-install-recommends "${missing[@]}")
if [ "$(id -u)" -eq 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  "${cmd[@]}"
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  sudo env DEBIAN_FRONTEND=noninteractive "${cmd[@]}"
else
  echo "install-deps: not root. Run this, then try again:" >&2
  echo "  sudo apt-get update && sudo ${cmd[*]}" >&2
  exit 1
fi
