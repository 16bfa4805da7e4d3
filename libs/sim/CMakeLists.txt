# The simulator, in two libraries:
#   signmap::sim_core  worlds (model, validation, YAML, built-ins), laser, robot,
#                      ground truth, scan plots. No camera; most tests use it.
#   signmap::sim       sim_core + the camera renderer, plate viewpoints and the
#                      data-set recorder.
set(SIM_CORE_SRCS
  builtin_worlds.cc
  ground_truth.cc
  laser.cc
  robot.cc
  scan_plot.cc
  world_validate.cc
  world_walls.cc
  world_yaml.cc
)
set(SIM_CORE_HDRS
  builtin_worlds.h
  ground_truth.h
  laser.h
  random.h
  robot.h
  scan_plot.h
  text_file.h
  world.h
  world_yaml.h
)
signmap_cc_library(
  NAME sim_core
  SRCS ${SIM_CORE_SRCS}
  HDRS ${SIM_CORE_HDRS}
  DEPS signmap::common absl::status absl::statusor absl::strings absl::str_format
       yaml-cpp opencv_core opencv_imgproc
)

signmap_cc_library(
  NAME sim
  SRCS camera.cc camera_effects.cc camera_raster.cc camera_scene.cc plate_look.cc recorder.cc text_texture.cc
       textures.cc texture_util.cc wall_texture.cc door_texture.cc viewpoints.cc
  HDRS camera.h camera_effects.h camera_raster.h camera_scene.h plate_look.h recorder.h text_texture.h
       textures.h texture_util.h viewpoints.h
  DEPS signmap::sim_core yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs opencv_freetype
       opencv_calib3d
)

# Unit tests beside the code. Those of the core link only sim_core.
foreach(t world_walls world_yaml builtin_worlds laser robot ground_truth)
  signmap_cc_test(NAME sim_${t}_test SRCS ${t}_test.cc DEPS signmap::sim_core LABELS sim)
endforeach()
signmap_cc_test(NAME sim_recorder_test SRCS recorder_test.cc DEPS signmap::sim LABELS sim)
signmap_cc_test(NAME sim_camera_test SRCS camera_test.cc viewpoints_test.cc
                DEPS signmap::sim opencv_calib3d opencv_features2d LABELS sim)
