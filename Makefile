# Thin wrapper over CMake. `make demo` and `make test` are the two commands of the README.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps build demo test bench sanitize fuzz clean

all: build

deps:
	scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

# Stabilizes the bundled sample into out/aero_shaky.stab.mp4 and prints its residual shake.
demo: build
	scripts/demo.sh $(BUILD)

# Speed and memory benchmark, figures only (scripts/bench_speed.sh; 15-17
# minutes on 2 quiet cores): aerohost against a bare x264 transcode and vid.stab on generated 480p,
# 720p, 1080p and depth clips, per-stage figures, core_bench. BENCH_FRAMES,
# BENCH_RUNS, BENCH_SET, BENCH_DIR, BENCH_SHAKE, BENCH_LONG=1 pass through the environment.
bench: build
	scripts/bench_speed.sh $(BUILD)

CTEST_ARGS ?=
test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, built by
# scripts/sanitized_build.sh in build-san/ with clang (-O1 -g1, the tests and
# the fuzz targets, no benchmarks). clang, because make fuzz (libFuzzer, clang
# only) uses this same build: the sanitized code is compiled once, not once with
# gcc for the suite and again with clang for the fuzz targets (CI has 2 cores).
# Every report of every process goes to build-san/sanitizer-reports/
# (log_path), so one in a child whose failure a test expects (aerohost exits 1,
# as ASan does) still fails the run. Left out (SAN_SKIP): tests that run code
# other tests already run under ASan, on longer clips, for figures. Under
# clang's ASan + UBSan + coverage they cost about 3x their Release time, and CI
# has 2 cores and 20 minutes for everything. They are: five of the six
# whole-clip detection seeds, the synth and depth scenes, stopping vehicles,
# the detection-mode, large-mover and static-camera comparisons (seed 1 runs
# the same detection path); e2e and the figure tests of eval (ShakeMetric,
# ResidualShake, PathEvalCli, the Cli still-mode, compare, PSNR and metrics
# figures: the other Cli tests and the fuzz targets run that code); the
# scene-cut and textureless clips (LargeMotion runs the same flagged path);
# the frei0r hosts' two-pass figure runs and their aerohost references
# (ffmpeg_draws_tracks runs both passes through ffmpeg, the bad-log tests all
# three hosts, frei0r.reorder the shared analysis in-process); the 10-bit
# shaky clip (Host.TenBit420SourceStaysTenBit and the planar plugin tests run
# 10 bits); the L1 window join and the automatic-zoom figure (other L1Path and
# PathPlan tests run the solver); the second after-stabilization mode test.
# scripts/sanitized_build.sh's build directory (no comment on the line: make keeps the spaces before one)
SAN_BUILD = build-san
SAN_REPORTS = $(CURDIR)/$(SAN_BUILD)/sanitizer-reports
SAN_ENV = ASAN_OPTIONS=log_path=$(SAN_REPORTS)/asan UBSAN_OPTIONS=log_path=$(SAN_REPORTS)/ubsan:print_stacktrace=1
SAN_SKIP = ^(Seeds/ShakyClip[.]DetectsAndTracksMovingObjects/seed[345678]|Scenes/SynthScene|Scenes/DepthScene|StoppingVehicles[.]|DetectionModes[.]|CameraMotion[.](LargeMover|LargeTextured|StaticCameraStaysStill)|PathEvalCli[.]|e2e|ShakeMetric[.]|ResidualShake[.]|Robustness[.](SceneCut|Textureless)|frei0r[.](reference_|ffmpeg_two_pass|ffmpeg_without_frame_times|melt_two_pass|melt_threads|gst_two_pass)|host[.]Damaged[.]TenBit|Cli[.](ShakeStillModeOnEncoded|StillThatDoesNotRegister|CompareWrites|MetricsOfOutputEqual|ShakeFrameToFrame|MetricsPsnrAgrees)|PluginObjects[.]AfterStabilizationModeDetectsInPass2|PathPlan[.]AutomaticZoom|L1Path[.]WindowsJoin)
# The build runs the test programs too (gtest_discover_tests lists their
# tests), so it runs with the same log_path.
sanitize: deps
	rm -rf $(SAN_REPORTS) && mkdir -p $(SAN_REPORTS)
	@status=0; \
	$(SAN_ENV) JOBS=$(JOBS) scripts/sanitized_build.sh || status=$$?; \
	if [ $$status = 0 ]; then \
	  cd $(SAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) -E "$(SAN_SKIP)" || status=$$?; fi; \
	if [ -n "$$(ls -A $(SAN_REPORTS))" ]; then \
	  echo "sanitize: sanitizer reports in $(SAN_REPORTS):"; head -n 60 $(SAN_REPORTS)/*; status=1; fi; \
	exit $$status

# libFuzzer targets (fuzz/), each run FUZZ_SECONDS: scripts/fuzz.sh builds the
# target `fuzzers` in make sanitize's build-san/ (clang), so after make sanitize
# it compiles nothing.
FUZZ_SECONDS ?= 60
fuzz: deps
	scripts/fuzz.sh $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD) $(SAN_BUILD) out
