# core: the algorithms. No file I/O, no FFmpeg.
add_library(aerostab_core STATIC
  src/similarity.cpp
  src/motion_model.cpp
  src/ransac.cpp
  src/feature_detector.cpp
  src/matcher.cpp
  src/frame_preparation.cpp
  src/motion_exclusion.cpp
  src/analyzer.cpp
  src/analysis_log.cpp
  src/camera_path.cpp
  src/smoother.cpp
  src/l1_path.cpp
  src/zoom.cpp
  src/border_filler.cpp
  src/neighbour_fill.cpp
  src/render_plan.cpp
  src/shake_refinement.cpp
  src/compensator.cpp
  src/planar.cpp
  src/assignment.cpp
  src/region_clustering.cpp
  src/box_geometry.cpp
  src/ground_map.cpp
  src/kalman_tracker.cpp
  src/association.cpp
  src/crossings.cpp
  src/track_lifecycle.cpp
  src/offline_stitching.cpp
  src/backfill.cpp
  src/robust_statistics.cpp
  src/residual_scoring.cpp
  src/frame_difference.cpp
  src/region_building.cpp
  src/moving_objects.cpp
  src/parallax.cpp
  src/point_tracker.cpp
)
target_include_directories(aerostab_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aerostab_core PUBLIC ${OpenCV_LIBS} Eigen3::Eigen)
target_include_directories(aerostab_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# COIN-OR Clp: the LP solver of the L1 camera path (l1_path.cpp).
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
target_link_libraries(aerostab_core PRIVATE PkgConfig::CLP)
