# aeroeval: the project's judge. `aerostab_eval` is the math (cv::Mat in,
# figures out, no file I/O); `aeroeval` is the CLI around it (video I/O, luma
# included, through aerostab_media from media/; temporary files through
# aerostab_common).

# video: pyramidal LK for the frame-to-frame mode. The top level finds the
# other modules; asking again here only adds `video`.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d calib3d imgcodecs video videostab)

add_library(aerostab_eval STATIC
  src/camera.cpp
  src/content_mask.cpp
  src/detection.cpp
  src/flow_refine.cpp
  src/frame_motion.cpp
  src/homography_fit.cpp
  src/large_mover.cpp
  src/liu.cpp
  src/lowpass.cpp
  src/mot.cpp
  src/mover_looks.cpp
  src/output_motion.cpp
  src/movers.cpp
  src/path_csv.cpp
  src/photometric_validity.cpp
  src/picture_mask.cpp
  src/psnr.cpp
  src/rng.cpp
  src/shake.cpp
  src/shake_model.cpp
  src/stab_path_csv.cpp
  src/still_registration.cpp
  src/synth.cpp
  src/view_path.cpp
  src/world3d.cpp
)
target_include_directories(aerostab_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(aerostab_eval SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(aerostab_eval PUBLIC
  opencv_core opencv_imgproc opencv_features2d opencv_calib3d opencv_video)
# core's Hungarian assignment and box IoU (detection.cpp): one of each in the project.
target_link_libraries(aerostab_eval PRIVATE aerostab_core)
target_compile_features(aerostab_eval PUBLIC cxx_std_17)

if(TARGET aerostab_media)
  add_executable(aeroeval
    cli/main.cpp
    cli/args.cpp
    cli/cmd_synth.cpp
    cli/cmd_synth3d.cpp
    cli/synth_io.cpp
    cli/cmd_shake.cpp
    cli/cmd_metrics.cpp
    cli/cmd_plot_path.cpp
    cli/cmd_compare.cpp
    cli/compare/clip_run.cpp
    cli/compare/clips.cpp
    cli/compare/path_report.cpp
    cli/compare/psnr_plot.cpp
    cli/compare/report.cpp
    cli/compare/shell.cpp
    cli/compare/system_after.cpp
    cli/compare/system_aerostab.cpp
    cli/compare/system_deshake.cpp
    cli/compare/system_opencv.cpp
    cli/compare/system_original.cpp
    cli/compare/system_runner.cpp
    cli/compare/system_variant.cpp
    cli/compare/system_vidstab.cpp
    cli/cmd_videostab.cpp
    cli/json.cpp
    cli/metrics_engine.cpp
    cli/metrics_options.cpp
    cli/video_io.cpp
    cli/view_path_measure.cpp
  )
  target_include_directories(aeroeval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_link_libraries(aeroeval PRIVATE aerostab_eval aerostab_media aerostab_common opencv_imgcodecs opencv_videostab)
  find_package(Threads REQUIRED)
  target_link_libraries(aeroeval PRIVATE Threads::Threads)
else()
  message(WARNING "aeroeval: target aerostab_media not defined (media/); building only the aerostab_eval library")
endif()
