# signmap::semantic_map — the semantic map's model, the MapStore interface
# with its SQLite engine, landmark merging, place search and the topological
# graph builder (issue 4; papers 000 §3.3, 001 §IV-C/D). No gRPC here.
signmap_cc_library(
  NAME semantic_map
  SRCS map_types.cc page_token.cc validation.cc topology.cc semantic_map.cc
       sqlite_db.cc sqlite_map_store.cc sqlite_map_store_layers.cc
  HDRS map_types.h page_token.h test_util.h map_store.h validation.h topology.h semantic_map.h
       sqlite_db.h sqlite_map_store.h sqlite_store_internal.h store_rows.h replica_test_cases.h migration_test_cases.h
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

# signmap::semantic_map_postgres — PostgresMapStore over libpq (Debian
# libpq-dev), for map-services running as several replicas.
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
signmap_cc_library(
  NAME semantic_map_postgres
  SRCS pg_conn.cc postgres_map_store.cc postgres_map_store_layers.cc
  HDRS pg_conn.h postgres_map_store.h postgres_store_internal.h
  DEPS signmap::semantic_map PkgConfig::LIBPQ absl::status absl::statusor absl::strings
       absl::str_format absl::synchronization
)

# signmap::map_store_factory — OpenMapStore("postgresql://…" or a file path).
signmap_cc_library(
  NAME map_store_factory
  SRCS map_store_factory.cc
  HDRS map_store_factory.h
  DEPS signmap::semantic_map signmap::semantic_map_postgres
)

# Starts a real PostgreSQL 15 server (Debian's postgresql package; run
# scripts/setup.sh) and runs the conformance suite and replica tests on it.
signmap_cc_test(
  NAME semantic_map_postgres_test
  SRCS map_store_conformance.cc postgres_map_store_test.cc postgres_test_server.cc
  DEPS signmap::map_store_factory
  LABELS integration postgres
  TIMEOUT 300
)

# signmap::semantic_map_exports — map_server PGM+YAML, GeoJSON, TUM, PCD and
# a PNG picture of a map (issue 4 "Exports and pictures").
signmap_cc_library(
  NAME semantic_map_exports
  SRCS exports.cc map_render.cc
  HDRS exports.h
  DEPS signmap::semantic_map signmap::datasets opencv_core opencv_imgproc opencv_imgcodecs
       opencv_freetype absl::status absl::statusor absl::strings absl::str_format
)

signmap_cc_test(
  NAME semantic_map_exports_test
  SRCS exports_test.cc
  DEPS signmap::semantic_map_exports
  LABELS unit
)
