# signmap-laser-maps: occupancy grids (PNG + map_server PGM/YAML) and corridor
# place-class statistics of the real CARMEN logs (data/carmen_corrected).
signmap_cc_binary(
  NAME laser_maps
  OUTPUT_NAME signmap-laser-maps
  SRCS main.cc
  DEPS signmap::laser signmap::datasets opencv_core opencv_imgcodecs absl::strings absl::str_format
)
