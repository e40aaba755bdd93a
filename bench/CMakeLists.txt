# core_bench: Google Benchmark micro-benchmarks of the core stages on a real
# frame (samples/aero1.jpg scaled to 1280x720 and 1920x1080). Optional: built
# only when Google Benchmark is found (Debian: libbenchmark-dev). `make bench`
# runs it (scripts/bench_speed.sh); alone:
#   build/bench/core_bench --benchmark_min_time=0.1
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video)  # this directory only
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE aerostab_core benchmark::benchmark opencv_video opencv_imgcodecs)
target_compile_definitions(core_bench PRIVATE AEROSTAB_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
