# The `signmap` command-line tool.
signmap_cc_library(
  NAME cli_commands
  SRCS args.cc sim_commands.cc
  HDRS args.h sim_commands.h
  DEPS signmap::sim absl::strings absl::str_format absl::statusor opencv_imgcodecs
)
signmap_cc_binary(NAME signmap_cli OUTPUT_NAME signmap SRCS main.cc DEPS signmap::cli_commands)

signmap_cc_test(NAME cli_test SRCS cli_test.cc DEPS signmap::cli_commands opencv_imgcodecs LABELS cli sim)
add_dependencies(cli_test signmap_cli)
