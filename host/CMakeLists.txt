# host/: aerohost, the headless two-pass host. It dlopen()s the plugin, knows
# only plugin/include/aerostab_plugin.h and never links the core; video goes
# through aerostab_media (media/), temporary files and paths through
# aerostab_common (common/). One file per part (src/main.cpp lists them).

# The command line alone, also linked by the libFuzzer target fuzz_aerohost_args.
add_library(aerohost_arguments STATIC src/arguments.cpp)
target_include_directories(aerohost_arguments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)

add_executable(aerohost
  src/main.cpp
  src/abi_frames.cpp
  src/decode_report.cpp
  src/input.cpp
  src/interrupt.cpp
  src/mot_writer.cpp
  src/object_options.cpp
  src/output_checks.cpp
  src/param_list.cpp
  src/pass1.cpp
  src/pass2.cpp
  src/pixel_formats.cpp
  src/plugin_loader.cpp
  src/progress.cpp
  src/stage_stats.cpp
)
# The C ABI header only (no target of plugin/ is linked).
target_include_directories(aerohost PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../plugin/include)
target_link_libraries(aerohost PRIVATE aerohost_arguments aerostab_media aerostab_common ${CMAKE_DL_LIBS})
