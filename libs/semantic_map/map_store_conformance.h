// The MapStore conformance suite: the contract of map_store.h as tests, run
// against every engine. An engine's test instantiates it with a factory:
//
//   INSTANTIATE_TEST_SUITE_P(Sqlite, MapStoreConformanceTest,
//       ::testing::Values(MapStoreFactory{"sqlite", [](const std::string& dir) {
//         return SqliteMapStore::Open({dir + "/map.db"}); }}),
//       [](const auto& info) { return info.param.name; });
//
// and lists map_store_conformance.cc in its SRCS (see CMakeLists.txt).
#pragma once

#include <functional>
#include <memory>
#include <ostream>
#include <string>

#include "absl/status/statusor.h"
#include "gtest/gtest.h"
#include "libs/semantic_map/map_store.h"
#include "libs/semantic_map/test_util.h"

namespace signmap::semantic_map::testing {

struct MapStoreFactory {
  std::string name;  // test name suffix: [A-Za-z0-9_]
  // Makes a fresh, empty store; `dir` is a scratch directory of this test,
  // removed afterwards.
  std::function<absl::StatusOr<std::unique_ptr<MapStore>>(const std::string& dir)> make;
};

// Test names show the engine's name, not the factory's bytes.
inline void PrintTo(const MapStoreFactory& factory, std::ostream* os) { *os << factory.name; }

class MapStoreConformanceTest : public ::testing::TestWithParam<MapStoreFactory> {
 protected:
  void SetUp() override;
  void TearDown() override;

  std::string dir_;
  std::unique_ptr<MapStore> store_;
};

}  // namespace signmap::semantic_map::testing
