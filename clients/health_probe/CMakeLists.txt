# signmap-health: a grpc_health_probe-style health checker for healthchecks.
signmap_cc_binary(
  NAME signmap-health
  OUTPUT_NAME signmap-health
  SRCS main.cc
  DEPS signmap::runtime_flags signmap::proto_grpc_health gRPC::grpc++
)
