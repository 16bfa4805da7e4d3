# signmap-traj-eval: ATE / RPE of a trajectory file against a reference, with
# evo's conventions and printout (libs/trajectory_eval).
signmap_cc_binary(
  NAME traj_eval
  OUTPUT_NAME signmap-traj-eval
  SRCS main.cc
  DEPS signmap::trajectory_eval signmap::datasets absl::strings
)
