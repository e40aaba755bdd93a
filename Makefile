# Thin wrapper over CMake. `make demo` and `make test` are the two commands of the README.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps build demo test sanitize fuzz clean

all: build

deps:
	scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

# Stabilizes the bundled sample into out/aero_shaky.stab.mp4 and prints its residual shake.
demo: build
	scripts/demo.sh $(BUILD)

CTEST_ARGS ?=
test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer. Every
# report of every process goes to build-asan/sanitizer-reports/ (log_path), so
# one in a child whose failure a test expects (aerohost exits 1, as ASan does)
# still fails the run. Five of the six whole-clip detection tests, the
# stopping-vehicles clip and the two synth scenes run the code of seed 1 on
# other data, for figures; under ASan they would take 9 of the run's minutes,
# so the sanitized run leaves them out.
SAN_REPORTS = $(CURDIR)/build-asan/sanitizer-reports
SAN_SKIP = ^(Seeds/ShakyClip[.]DetectsAndTracksMovingObjects/seed[345678]|Scenes/SynthScene|StoppingVehicles[.])
sanitize:
	rm -rf $(SAN_REPORTS) && mkdir -p $(SAN_REPORTS)
	@status=0; \
	ASAN_OPTIONS=log_path=$(SAN_REPORTS)/asan UBSAN_OPTIONS=log_path=$(SAN_REPORTS)/ubsan:print_stacktrace=1 \
	  $(MAKE) test BUILD=build-asan CMAKE_FLAGS="-DAEROSTAB_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo" \
	    CTEST_ARGS='-E "$(SAN_SKIP)"' || status=$$?; \
	if [ -n "$$(ls -A $(SAN_REPORTS))" ]; then \
	  echo "sanitize: sanitizer reports in $(SAN_REPORTS):"; head -n 60 $(SAN_REPORTS)/*; status=1; fi; \
	exit $$status

# libFuzzer targets (fuzz/) built with clang in build-fuzz, each run FUZZ_SECONDS.
FUZZ_SECONDS ?= 60
fuzz: deps
	scripts/fuzz.sh $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD) build-asan build-fuzz out
