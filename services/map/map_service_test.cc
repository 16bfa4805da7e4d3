// MapService in-process on a ServiceHost (OS-chosen port), called through a
// real channel: merging through the API, search with misreads, pagination,
// idempotency, occupancy grids, topology and bad input statuses.
#include "services/map/map_service.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/map/map_service_test_host.h"

namespace signmap::map_service {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

v1::TextObservation Read(const std::string& text, double x, double y = 1.0) {
  v1::TextObservation o;
  o.set_text(text);
  o.set_confidence(0.9);
  o.mutable_position()->set_x_m(x);
  o.mutable_position()->set_y_m(y);
  o.mutable_position()->set_z_m(1.5);
  o.mutable_normal()->set_y(-1.0);
  return o;
}

class MapServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(server_.Start({}, "office", "Office, 2nd floor").ok());
    EXPECT_EQ(server_.created_map().name(), "maps/office");
  }

  template <typename Method, typename Request, typename Response>
  grpc::Status Call(Method method, const Request& request, Response* response) {
    return server_.Call(method, request, response, 10);
  }

  grpc::Status Add(const std::vector<v1::TextObservation>& reads,
                   const std::string& request_id = "",
                   v1::BatchCreateTextObservationsResponse* response = nullptr) {
    v1::BatchCreateTextObservationsRequest request;
    request.set_parent("maps/office");
    request.set_request_id(request_id);
    for (const auto& r : reads) *request.add_observations() = r;
    v1::BatchCreateTextObservationsResponse ignored;
    return Call(&v1::MapService::Stub::BatchCreateTextObservations, request,
                response != nullptr ? response : &ignored);
  }

  std::vector<v1::TextLandmark> Landmarks() {
    v1::ListTextLandmarksRequest request;
    request.set_parent("maps/office");
    request.set_page_size(1000);
    v1::ListTextLandmarksResponse response;
    EXPECT_TRUE(Call(&v1::MapService::Stub::ListTextLandmarks, request, &response).ok());
    return {response.text_landmarks().begin(), response.text_landmarks().end()};
  }

  std::vector<v1::PlaceMatch> Search(const std::string& query) {
    v1::SearchPlacesRequest request;
    request.set_parent("maps/office");
    request.set_query(query);
    v1::SearchPlacesResponse response;
    const grpc::Status status = Call(&v1::MapService::Stub::SearchPlaces, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return {response.matches().begin(), response.matches().end()};
  }

  testing::MapServiceTestHost server_;
};

TEST_F(MapServiceTest, PartialReadsAtOnePlaceBecomeJohnSmith) {
  v1::BatchCreateTextObservationsResponse response;
  ASSERT_TRUE(Add({Read("John Sn", 3.0)}).ok());
  ASSERT_TRUE(Add({Read("in Smith", 3.1)}, "", &response).ok());
  ASSERT_EQ(response.landmarks_size(), 1);
  EXPECT_EQ(response.landmarks(0).text(), "John Smith");
  EXPECT_EQ(response.landmarks(0).kind(), v1::LANDMARK_KIND_NAME);
  const auto landmarks = Landmarks();
  ASSERT_EQ(landmarks.size(), 1u);
  EXPECT_EQ(landmarks[0].text(), "John Smith");
  EXPECT_EQ(landmarks[0].observation_count(), 2);
  EXPECT_THAT(landmarks[0].name(), HasSubstr("maps/office/textLandmarks/"));
}

TEST_F(MapServiceTest, DuplicatesMergeAndDistantReadsStaySeparate) {
  ASSERT_TRUE(Add({Read("512", 1.0), Read("512", 1.2), Read("512", 6.0)}).ok());
  const auto landmarks = Landmarks();
  ASSERT_EQ(landmarks.size(), 2u);
  EXPECT_EQ(landmarks[0].observation_count(), 2);
  EXPECT_EQ(landmarks[0].kind(), v1::LANDMARK_KIND_ROOM_NUMBER);
  EXPECT_NEAR(landmarks[0].position().x_m(), 1.1, 1e-9);
  EXPECT_EQ(landmarks[1].observation_count(), 1);
  v1::RemergeLandmarksRequest remerge;
  remerge.set_parent("maps/office");
  v1::RemergeLandmarksResponse remerged;
  ASSERT_TRUE(Call(&v1::MapService::Stub::RemergeLandmarks, remerge, &remerged).ok());
  EXPECT_EQ(remerged.text_landmarks_size(), 2);
}

TEST_F(MapServiceTest, SearchToleratesSubstringsAndMisreads) {
  ASSERT_TRUE(Add({Read("Dr. John Smith", 1.0), Read("512", 5.0), Read("502", 9.0),
                   Read("522", 13.0), Read("Anna Weber", 17.0)})
                  .ok());
  auto smith = Search("smith");
  ASSERT_FALSE(smith.empty());
  EXPECT_EQ(smith[0].landmark().text(), "Dr. John Smith");
  EXPECT_DOUBLE_EQ(smith[0].normalized_score(), 1.0);
  auto room = Search("room 5l2");
  ASSERT_FALSE(room.empty());
  EXPECT_EQ(room[0].landmark().text(), "512");
  EXPECT_GT(room[0].score(), room.size() > 1 ? room[1].score() : 0);
}

TEST_F(MapServiceTest, ListsPaginateWithTokens) {
  std::vector<v1::TextObservation> reads;
  for (int i = 0; i < 7; ++i) reads.push_back(Read(absl::StrCat(100 + i), 2.0 * i));
  ASSERT_TRUE(Add(reads).ok());
  v1::ListTextLandmarksRequest request;
  request.set_parent("maps/office");
  request.set_page_size(3);
  std::vector<std::string> texts;
  std::vector<int> sizes;
  while (true) {
    v1::ListTextLandmarksResponse response;
    ASSERT_TRUE(Call(&v1::MapService::Stub::ListTextLandmarks, request, &response).ok());
    sizes.push_back(response.text_landmarks_size());
    for (const auto& l : response.text_landmarks()) texts.push_back(l.text());
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  EXPECT_THAT(sizes, ElementsAre(3, 3, 1));
  EXPECT_THAT(texts, ElementsAre("100", "101", "102", "103", "104", "105", "106"));
  request.set_page_token("not-a-token");
  v1::ListTextLandmarksResponse response;
  EXPECT_EQ(Call(&v1::MapService::Stub::ListTextLandmarks, request, &response).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  v1::CreateMapRequest create;
  create.set_map_id("hotel");
  v1::CreateMapResponse created;
  ASSERT_TRUE(Call(&v1::MapService::Stub::CreateMap, create, &created).ok());
  v1::ListMapsRequest list;
  list.set_page_size(1);
  v1::ListMapsResponse maps;
  ASSERT_TRUE(Call(&v1::MapService::Stub::ListMaps, list, &maps).ok());
  ASSERT_EQ(maps.maps_size(), 1);
  EXPECT_EQ(maps.maps(0).name(), "maps/hotel");
  list.set_page_token(maps.next_page_token());
  ASSERT_TRUE(Call(&v1::MapService::Stub::ListMaps, list, &maps).ok());
  EXPECT_EQ(maps.maps(0).name(), "maps/office");
  EXPECT_EQ(maps.maps(0).text_observation_count(), 7);
  EXPECT_TRUE(maps.next_page_token().empty());
}

TEST_F(MapServiceTest, SameRequestIdIsStoredOnce) {
  v1::BatchCreateTextObservationsResponse first, second;
  ASSERT_TRUE(Add({Read("512", 1.0), Read("Anna Weber", 4.0)}, "robot-7/batch-1", &first).ok());
  ASSERT_TRUE(Add({Read("512", 1.0), Read("Anna Weber", 4.0)}, "robot-7/batch-1", &second).ok());
  EXPECT_FALSE(first.replayed());
  EXPECT_TRUE(second.replayed());
  EXPECT_EQ(first.observations(0).name(), second.observations(0).name());
  v1::GetMapRequest get;
  get.set_name("maps/office");
  v1::GetMapResponse map;
  ASSERT_TRUE(Call(&v1::MapService::Stub::GetMap, get, &map).ok());
  EXPECT_EQ(map.map().text_observation_count(), 2);
  EXPECT_EQ(Landmarks()[0].observation_count(), 1);
  EXPECT_EQ(Add({Read("513", 1.0)}, "robot-7/batch-1").error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
}

TEST_F(MapServiceTest, BadInputGetsTheRightStatus) {
  auto nan = Read("512", 0.0);
  nan.mutable_position()->set_x_m(std::nan(""));
  grpc::Status s = Add({Read("1", 0), Read("2", 0), Read("3", 0), nan});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "observations[3].position.x_m: not finite");
  s = Add({Read("", 0)});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "observations[0].text: empty");
  auto no_position = Read("512", 0);
  no_position.clear_position();
  EXPECT_EQ(Add({no_position}).error_message(), "observations[0].position: required");
  auto confident = Read("512", 0);
  confident.set_confidence(1.5);
  EXPECT_THAT(Add({confident}).error_message(), HasSubstr("observations[0].confidence"));
  EXPECT_THAT(Add(std::vector<v1::TextObservation>(10001, Read("x", 0))).error_message(),
              HasSubstr("10001 items exceed the limit of 10000"));
  EXPECT_EQ(Add({}).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  v1::BatchCreateTextObservationsRequest unknown;
  unknown.set_parent("maps/nowhere");
  *unknown.add_observations() = Read("512", 0);
  v1::BatchCreateTextObservationsResponse response;
  EXPECT_EQ(
      Call(&v1::MapService::Stub::BatchCreateTextObservations, unknown, &response).error_code(),
      grpc::StatusCode::NOT_FOUND);
  unknown.set_parent("buildings/x");
  EXPECT_EQ(
      Call(&v1::MapService::Stub::BatchCreateTextObservations, unknown, &response).error_code(),
      grpc::StatusCode::INVALID_ARGUMENT);
  v1::CreateMapRequest dup;
  dup.set_map_id("office");
  v1::CreateMapResponse created;
  EXPECT_EQ(Call(&v1::MapService::Stub::CreateMap, dup, &created).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  dup.set_map_id("Bad Id");
  EXPECT_EQ(Call(&v1::MapService::Stub::CreateMap, dup, &created).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  v1::SearchPlacesRequest empty_query;
  empty_query.set_parent("maps/office");
  v1::SearchPlacesResponse matches;
  EXPECT_EQ(Call(&v1::MapService::Stub::SearchPlaces, empty_query, &matches).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  v1::GetMapRequest get;
  get.set_name("maps/nowhere");
  v1::GetMapResponse map;
  EXPECT_EQ(Call(&v1::MapService::Stub::GetMap, get, &map).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(Landmarks().empty());
}

v1::MapPoint Point(int64_t id, double x, double y, double z, std::string descriptor = "") {
  v1::MapPoint p;
  p.set_map_point_id(id);
  p.mutable_position()->set_x_m(x);
  p.mutable_position()->set_y_m(y);
  p.mutable_position()->set_z_m(z);
  p.add_keyframe_ids(id / 10);
  p.add_keyframe_ids(id / 10 + 1);
  p.set_feature_descriptor(std::move(descriptor));
  return p;
}

// A 32-byte descriptor with every byte different, NUL and 0xff included.
std::string Descriptor(int seed) {
  std::string d;
  for (int b = 0; b < 32; ++b) d.push_back(static_cast<char>((b * 37 + seed) & 0xff));
  return d;
}

TEST_F(MapServiceTest, MapPointsRoundTripIdempotentAndPaginated) {
  v1::BatchCreateMapPointsRequest request;
  request.set_parent("maps/office");
  request.set_request_id("slam-1/points-1");
  for (int i = 1; i <= 25; ++i) {
    // Ids out of order: the list comes back ascending.
    const int64_t id = (i * 7) % 25 + 100;
    *request.add_map_points() = Point(id, 0.1 * id, -2.0, 1.25, i % 2 ? Descriptor(i) : "");
  }
  v1::BatchCreateMapPointsResponse first, second;
  ASSERT_TRUE(Call(&v1::MapService::Stub::BatchCreateMapPoints, request, &first).ok());
  ASSERT_EQ(first.map_point_names_size(), 25);
  EXPECT_EQ(first.map_point_names(0), "maps/office/mapPoints/107");
  EXPECT_FALSE(first.replayed());
  ASSERT_TRUE(Call(&v1::MapService::Stub::BatchCreateMapPoints, request, &second).ok());
  EXPECT_TRUE(second.replayed());
  EXPECT_EQ(second.map_point_names(24), first.map_point_names(24));
  // The same request id with another payload is refused; nothing is written.
  request.mutable_map_points(3)->set_feature_descriptor(Descriptor(99));
  EXPECT_EQ(Call(&v1::MapService::Stub::BatchCreateMapPoints, request, &second).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  // A new request with a taken id: ALREADY_EXISTS, all or nothing.
  v1::BatchCreateMapPointsRequest taken;
  taken.set_parent("maps/office");
  *taken.add_map_points() = Point(1, 0, 0, 0);
  *taken.add_map_points() = Point(107, 0, 0, 0);
  EXPECT_EQ(Call(&v1::MapService::Stub::BatchCreateMapPoints, taken, &second).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);

  v1::ListMapPointsRequest list;
  list.set_parent("maps/office");
  list.set_page_size(10);
  std::vector<v1::MapPoint> listed;
  int pages = 0;
  do {
    v1::ListMapPointsResponse page;
    ASSERT_TRUE(Call(&v1::MapService::Stub::ListMapPoints, list, &page).ok());
    listed.insert(listed.end(), page.map_points().begin(), page.map_points().end());
    list.set_page_token(page.next_page_token());
    ++pages;
  } while (!list.page_token().empty() && pages < 10);
  EXPECT_EQ(pages, 3);
  ASSERT_EQ(listed.size(), 25u);
  for (size_t i = 0; i < listed.size(); ++i) {
    const v1::MapPoint& got = listed[i];
    EXPECT_EQ(got.map_point_id(), static_cast<int64_t>(100 + i));
    EXPECT_EQ(got.name(), absl::StrCat("maps/office/mapPoints/", 100 + i));
    EXPECT_DOUBLE_EQ(got.position().x_m(), 0.1 * got.map_point_id());
    EXPECT_DOUBLE_EQ(got.position().y_m(), -2.0);
    EXPECT_THAT(got.keyframe_ids(),
                ElementsAre(got.map_point_id() / 10, got.map_point_id() / 10 + 1));
  }
  // Descriptors as first stored (the refused retry changed nothing).
  for (int i = 1; i <= 25; ++i) {
    const int64_t id = (i * 7) % 25 + 100;
    EXPECT_EQ(listed[id - 100].feature_descriptor(), i % 2 ? Descriptor(i) : "") << id;
  }
  v1::GetMapRequest get;
  get.set_name("maps/office");
  v1::GetMapResponse map;
  ASSERT_TRUE(Call(&v1::MapService::Stub::GetMap, get, &map).ok());
  EXPECT_EQ(map.map().map_point_count(), 25);
}

TEST_F(MapServiceTest, BadMapPointsGetTheRightStatus) {
  const auto create = [this](std::vector<v1::MapPoint> points,
                             const std::string& parent = "maps/office") {
    v1::BatchCreateMapPointsRequest request;
    request.set_parent(parent);
    for (auto& p : points) *request.add_map_points() = std::move(p);
    v1::BatchCreateMapPointsResponse response;
    return Call(&v1::MapService::Stub::BatchCreateMapPoints, request, &response);
  };
  const auto expect_invalid = [](const grpc::Status& s, const std::string& message) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_EQ(s.error_message(), message);
  };
  auto nan = Point(3, 0, 0, 0);
  nan.mutable_position()->set_z_m(std::nan(""));
  expect_invalid(create({Point(1, 0, 0, 0), Point(2, 0, 0, 0), nan}),
                 "map_points[2].position.z_m: not finite");
  auto inf = Point(3, 0, 0, 0);
  inf.mutable_position()->set_x_m(std::numeric_limits<double>::infinity());
  expect_invalid(create({inf}), "map_points[0].position.x_m: not finite");
  auto no_position = Point(3, 0, 0, 0);
  no_position.clear_position();
  expect_invalid(create({Point(1, 0, 0, 0), no_position}), "map_points[1].position: required");
  expect_invalid(
      create({Point(1, 0, 0, 0, std::string(16, 'x'))}),
      "map_points[0].feature_descriptor: 16 bytes; must be empty or 32 (a 256-bit binary "
      "descriptor)");
  expect_invalid(
      create({Point(1, 0, 0, 0, std::string(33, 'x'))}),
      "map_points[0].feature_descriptor: 33 bytes; must be empty or 32 (a 256-bit binary "
      "descriptor)");
  expect_invalid(create({Point(0, 0, 0, 0)}), "map_points[0].map_point_id: must be > 0");
  expect_invalid(create({Point(4, 0, 0, 0), Point(4, 1, 0, 0)}),
                 "map_points[1].map_point_id: duplicate id");
  expect_invalid(create(std::vector<v1::MapPoint>(10001, Point(1, 0, 0, 0))),
                 "map_points: 10001 items exceed the limit of 10000");
  expect_invalid(create({}), "map_points: empty batch");
  EXPECT_EQ(create({Point(1, 0, 0, 0)}, "maps/nowhere").error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(create({Point(1, 0, 0, 0)}, "buildings/x").error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  v1::ListMapPointsRequest list;
  list.set_parent("maps/nowhere");
  v1::ListMapPointsResponse page;
  EXPECT_EQ(Call(&v1::MapService::Stub::ListMapPoints, list, &page).error_code(),
            grpc::StatusCode::NOT_FOUND);
  list.set_parent("maps/office");
  list.set_page_token("not-a-token");
  EXPECT_EQ(Call(&v1::MapService::Stub::ListMapPoints, list, &page).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  // Nothing was stored by the refused batches.
  list.clear_page_token();
  ASSERT_TRUE(Call(&v1::MapService::Stub::ListMapPoints, list, &page).ok());
  EXPECT_EQ(page.map_points_size(), 0);
  EXPECT_TRUE(page.next_page_token().empty());
}

// ListKeyframes refuses what ListMapPoints refuses: an unknown map, a
// parent that is no map name, a forged page token.
TEST_F(MapServiceTest, BadKeyframeListsGetTheRightStatus) {
  v1::ListKeyframesRequest list;
  v1::ListKeyframesResponse page;
  list.set_parent("maps/nowhere");
  EXPECT_EQ(Call(&v1::MapService::Stub::ListKeyframes, list, &page).error_code(),
            grpc::StatusCode::NOT_FOUND);
  list.set_parent("buildings/x");
  grpc::Status s = Call(&v1::MapService::Stub::ListKeyframes, list, &page);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("parent"));
  list.set_parent("maps/office");
  list.set_page_token("not-a-token");
  EXPECT_EQ(Call(&v1::MapService::Stub::ListKeyframes, list, &page).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  list.clear_page_token();
  ASSERT_TRUE(Call(&v1::MapService::Stub::ListKeyframes, list, &page).ok());
  EXPECT_EQ(page.keyframes_size(), 0);
  EXPECT_TRUE(page.next_page_token().empty());
}

TEST_F(MapServiceTest, OccupancyGridRoundTripsWithVersions) {
  v1::PutOccupancyGridRequest put;
  put.set_parent("maps/office");
  put.mutable_grid()->set_width(2);
  put.mutable_grid()->set_height(2);
  put.mutable_grid()->set_resolution_m(0.05);
  put.mutable_grid()->set_cells(std::string("\xff\x00\x64\x32", 4));
  v1::PutOccupancyGridResponse stored;
  ASSERT_TRUE(Call(&v1::MapService::Stub::PutOccupancyGrid, put, &stored).ok());
  EXPECT_EQ(stored.version(), 1);
  v1::GetOccupancyGridRequest get;
  get.set_parent("maps/office");
  v1::GetOccupancyGridResponse got;
  ASSERT_TRUE(Call(&v1::MapService::Stub::GetOccupancyGrid, get, &got).ok());
  EXPECT_EQ(got.grid().cells(), std::string("\xff\x00\x64\x32", 4));
  EXPECT_EQ(got.grid().version(), 1);
  put.mutable_grid()->set_cells(std::string("\x65\x00\x00\x00", 4));  // 101: not a valid cell
  grpc::Status s = Call(&v1::MapService::Stub::PutOccupancyGrid, put, &stored);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("grid.cells[0]"));
}

TEST_F(MapServiceTest, BuildsAChainGraphForAStraightCorridor) {
  v1::BatchCreateKeyframesRequest keyframes;
  keyframes.set_parent("maps/office");
  for (int i = 0; i <= 40; ++i) {
    v1::Keyframe* k = keyframes.add_keyframes();
    k->set_keyframe_id(i + 1);
    k->mutable_stamp()->set_seconds(1000 + i);
    k->mutable_pose()->mutable_position()->set_x_m(0.25 * i);
  }
  v1::BatchCreateKeyframesResponse stored;
  ASSERT_TRUE(Call(&v1::MapService::Stub::BatchCreateKeyframes, keyframes, &stored).ok());
  EXPECT_EQ(stored.keyframe_names(0), "maps/office/keyframes/1");
  ASSERT_TRUE(Add({Read("510", 2.0, 0.9), Read("512", 5.0, -0.9), Read("514", 8.0, 0.9)}).ok());
  v1::BuildTopologicalGraphRequest build;
  build.set_parent("maps/office");
  v1::BuildTopologicalGraphResponse built;
  ASSERT_TRUE(Call(&v1::MapService::Stub::BuildTopologicalGraph, build, &built).ok());
  EXPECT_EQ(built.graph().nodes_size(), 5);
  ASSERT_EQ(built.graph().edges_size(), 4);
  double total = 0;
  for (const auto& e : built.graph().edges()) total += e.length_m();
  EXPECT_NEAR(total, 10.0, 1e-9);
  v1::GetTopologicalGraphRequest get;
  get.set_parent("maps/office");
  v1::GetTopologicalGraphResponse got;
  ASSERT_TRUE(Call(&v1::MapService::Stub::GetTopologicalGraph, get, &got).ok());
  EXPECT_EQ(got.graph().nodes_size(), 5);
  int doors = 0;
  for (const auto& n : got.graph().nodes()) {
    if (n.kind() == v1::TOPOLOGICAL_NODE_KIND_DOOR) {
      ++doors;
      EXPECT_THAT(n.landmark(), HasSubstr("maps/office/textLandmarks/"));
    }
  }
  EXPECT_EQ(doors, 3);
}

}  // namespace
}  // namespace signmap::map_service
