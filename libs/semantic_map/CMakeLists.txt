# signmap::semantic_map — the semantic map's model, the MapStore interface
# with its SQLite engine, landmark merging, place search and the topological
# graph builder (issue 4; papers 000 §3.3, 001 §IV-C/D). No gRPC here.
signmap_cc_library(
  NAME semantic_map
  SRCS map_types.cc page_token.cc validation.cc topology.cc semantic_map.cc
       sqlite_db.cc sqlite_map_store.cc sqlite_map_store_layers.cc
  HDRS map_types.h page_token.h test_util.h map_store.h validation.h topology.h semantic_map.h
       sqlite_db.h sqlite_map_store.h sqlite_store_internal.h
  DEPS signmap::text signmap::common SQLite::SQLite3 absl::status absl::statusor
       absl::strings absl::synchronization absl::time Eigen3::Eigen
)

# The MapStore conformance suite is compiled into each engine's test binary
# (a static library would drop its unreferenced test registrations): add
# map_store_conformance.cc to SRCS and instantiate it with a factory, as
# sqlite_map_store_test.cc does.
signmap_cc_test(
  NAME semantic_map_store_test
  SRCS map_store_conformance.cc sqlite_map_store_test.cc
  DEPS signmap::semantic_map
  LABELS unit
)

signmap_cc_test(
  NAME semantic_map_test
  SRCS semantic_map_test.cc topology_test.cc validation_test.cc
  DEPS signmap::semantic_map
  LABELS unit
)

# Ingest and search throughput (issue 4 targets: SearchPlaces p99 <= 5 ms
# over 10,000 landmarks; >= 2,000 observations/s with merging on one core).
signmap_cc_binary(
  NAME map_bench
  SRCS map_bench.cc
  DEPS signmap::semantic_map
)
