# aerostab.so: the C ABI (include/aerostab_plugin.h) over core/.
# The plugin's sources are compiled once, into an object library that aerostab.so,
# the frei0r module and the fuzz targets (fuzz/) all link: a MODULE cannot be linked.
add_library(aerostab_plugin_objects OBJECT
  src/entry_points.cpp src/instance.cpp src/analysis.cpp src/render.cpp src/objects.cpp
  src/param_registry.cpp src/path_csv.cpp src/frame_fingerprint.cpp src/frame_times.cpp)
set_target_properties(aerostab_plugin_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(aerostab_plugin_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(aerostab_plugin_objects PUBLIC aerostab_core aerostab_common)

add_library(aerostab_plugin MODULE $<TARGET_OBJECTS:aerostab_plugin_objects>)
set_target_properties(aerostab_plugin PROPERTIES
  OUTPUT_NAME aerostab PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(aerostab_plugin PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aerostab_plugin PRIVATE aerostab_core aerostab_common)
# Resolve everything at link time: a missing symbol must fail the build, not the host's dlopen.
# Not with clang's sanitizers: clang links its ASan/UBSan runtime (and the coverage
# callbacks of -fsanitize=fuzzer-no-link) statically into executables only and leaves
# a shared object's __asan_*, __ubsan_* and __sanitizer_cov_* undefined, to be bound
# at load time to the runtime the executable exports (aerohost, the tests) or to the
# preloaded libclang_rt.asan-x86_64.so (ffmpeg, melt, gst-launch: tests/frei0r).
# gcc links libasan.so/libubsan.so into the module itself, so it keeps the check.
set(AEROSTAB_MODULE_LINK_OPTIONS -Wl,--no-undefined)
if(AEROSTAB_WITH_SANITIZERS AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(AEROSTAB_MODULE_LINK_OPTIONS "")
endif()
target_link_options(aerostab_plugin PRIVATE ${AEROSTAB_MODULE_LINK_OPTIONS})

# Header-only target for hosts: the ABI header and nothing else.
add_library(aerostab_plugin_abi INTERFACE)
target_include_directories(aerostab_plugin_abi INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# frei0r filter: a sibling aerostab.so in <build>/frei0r-1/ that ffmpeg (-vf frei0r),
# MLT (melt, Kdenlive, Shotcut) and GStreamer (frei0r-filter-aerostab) load. The
# adapter (src/frei0r/) talks to the C ABI only, linked into the same module
# with the plugin's objects, over the same core. See docs/frei0r.md.
find_path(AEROSTAB_FREI0R_INCLUDE_DIR frei0r.h)
option(AEROSTAB_BUILD_FREI0R "Build the frei0r filter (needs frei0r.h, Debian: frei0r-plugins-dev)" ON)
if(AEROSTAB_BUILD_FREI0R AND AEROSTAB_FREI0R_INCLUDE_DIR)
  set(AEROSTAB_FREI0R_SOURCES src/frei0r/entry_points.cpp src/frei0r/params.cpp src/frei0r/analysis_session.cpp
      src/frei0r/render.cpp src/frei0r/abi.cpp src/frei0r/messages.cpp src/frei0r/host_quirks.cpp)
  # The adapter sees the ABI header, frei0r.h and the path helpers only (no core/, no
  # plugin internals): that it goes through the ABI is checked by the compiler.
  add_library(aerostab_frei0r_adapter OBJECT ${AEROSTAB_FREI0R_SOURCES})
  set_target_properties(aerostab_frei0r_adapter PROPERTIES
    POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(aerostab_frei0r_adapter PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                             ${AEROSTAB_FREI0R_INCLUDE_DIR})
  target_include_directories(aerostab_frei0r_adapter PRIVATE
                             $<TARGET_PROPERTY:aerostab_common,INTERFACE_INCLUDE_DIRECTORIES>)

  add_library(aerostab_frei0r MODULE $<TARGET_OBJECTS:aerostab_frei0r_adapter>
              $<TARGET_OBJECTS:aerostab_plugin_objects>)
  set_target_properties(aerostab_frei0r PROPERTIES
    OUTPUT_NAME aerostab PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/frei0r-1)
  target_link_libraries(aerostab_frei0r PRIVATE aerostab_core aerostab_common)
  target_link_options(aerostab_frei0r PRIVATE ${AEROSTAB_MODULE_LINK_OPTIONS})
  # ffmpeg, MLT and GStreamer all search /usr/local/lib/frei0r-1 and /usr/lib/frei0r-1
  # (not the multiarch libdir), or the directories in FREI0R_PATH.
  set(AEROSTAB_FREI0R_INSTALL_DIR "lib/frei0r-1" CACHE STRING
      "Where 'install' puts the frei0r aerostab.so (relative to CMAKE_INSTALL_PREFIX, or absolute)")
  install(TARGETS aerostab_frei0r LIBRARY DESTINATION ${AEROSTAB_FREI0R_INSTALL_DIR} COMPONENT frei0r)
elseif(AEROSTAB_BUILD_FREI0R)
  message(STATUS "frei0r.h not found (Debian: frei0r-plugins-dev): the frei0r filter is not built")
endif()
