# media/: aerostab_media, the FFmpeg (libav*) side of aerostab — decode a
# video to packed BGR24/RGBA, the decoder's planar YUV or its luma plane;
# encode H.264 with the input's audio copied. Used by host/ (aerohost), eval/
# (aeroeval) and the tests; knows nothing of the stabilizer. Expects
# PkgConfig::LIBAV (libavformat libavcodec libswscale libavutil) from the
# top-level CMakeLists.
add_library(aerostab_media STATIC
  src/libav_util.cpp
  src/video_reader.cpp
  src/video_writer.cpp
  src/container.cpp
)
target_include_directories(aerostab_media PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aerostab_media PUBLIC PkgConfig::LIBAV)
