// MapService keyframe pages over a real channel with gRPC's default 4 MiB
// receive limit: pages are cut by encoded size as well as by count (so a map
// of keyframes with 10,000 features each stays readable), the page token
// continues after the last keyframe sent, and keyframe camera intrinsics
// round-trip, are counted (visual_keyframe_count) and are validated naming
// the field.
#include <chrono>
#include <cstdio>
#include <memory>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"
#include "services/map/map_service_test_host.h"

namespace signmap::map_service {
namespace {

using ::testing::HasSubstr;

// A visual keyframe with `features` deterministic keypoints.
v1::Keyframe VisualKeyframe(int64_t id, int features) {
  v1::Keyframe k;
  k.set_keyframe_id(id);
  k.mutable_stamp()->set_seconds(1'700'000'000 + id);
  k.mutable_pose()->mutable_position()->set_x_m(0.5 * static_cast<double>(id));
  k.mutable_pose()->mutable_orientation()->set_w(1.0);
  k.set_camera_id("robot-a/camera");
  v1::KeyframeCamera* c = k.mutable_camera();
  c->set_width_px(640);
  c->set_height_px(480);
  c->set_fx_px(525.0);
  c->set_fy_px(525.0);
  c->set_cx_px(319.5);
  c->set_cy_px(239.5);
  for (int i = 0; i < features; ++i) {
    v1::KeyframeFeature* f = k.add_features();
    f->set_x_px(static_cast<float>((i * 37 + id) % 640) + 0.25f);
    f->set_y_px(static_cast<float>((i * 11) % 480) + 0.5f);
    f->set_octave(i % 8);
    f->set_size_px(31.0f);
    f->set_angle_deg(static_cast<float>(i % 360));
    std::string d(32, '\0');
    for (int b = 0; b < 32; ++b) d[b] = static_cast<char>((b * 31 + i * 7 + id) & 0xff);
    f->set_feature_descriptor(d);
    f->set_map_point_id(i % 3 == 0 ? 0 : 100000 * id + i);
  }
  return k;
}

class MapServiceKeyframesTest : public ::testing::Test {
 protected:
  // Default channel arguments: the client accepts at most 4 MiB.
  void Start(MapServiceOptions options) { ASSERT_TRUE(server_.Start(options, "office").ok()); }

  template <typename Method, typename Request, typename Response>
  grpc::Status Call(Method method, const Request& request, Response* response) {
    return server_.Call(method, request, response, 30);
  }

  grpc::Status Put(const std::vector<v1::Keyframe>& keyframes) {
    v1::BatchCreateKeyframesRequest request;
    request.set_parent("maps/office");
    for (const v1::Keyframe& k : keyframes) *request.add_keyframes() = k;
    v1::BatchCreateKeyframesResponse response;
    return Call(&v1::MapService::Stub::BatchCreateKeyframes, request, &response);
  }

  // Every page of ListKeyframes with `page_size`; fails the test on an error.
  std::vector<v1::ListKeyframesResponse> Pages(int page_size) {
    std::vector<v1::ListKeyframesResponse> pages;
    std::string token;
    do {
      v1::ListKeyframesRequest request;
      request.set_parent("maps/office");
      request.set_page_size(page_size);
      request.set_page_token(token);
      v1::ListKeyframesResponse response;
      const grpc::Status s = Call(&v1::MapService::Stub::ListKeyframes, request, &response);
      EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
      if (!s.ok()) break;
      token = response.next_page_token();
      pages.push_back(std::move(response));
    } while (!token.empty() && pages.size() < 1000);
    return pages;
  }

  v1::Map GetMap() {
    v1::GetMapRequest request;
    request.set_name("maps/office");
    v1::GetMapResponse response;
    EXPECT_TRUE(Call(&v1::MapService::Stub::GetMap, request, &response).ok());
    return response.map();
  }

  testing::MapServiceTestHost server_;
};

// 12 keyframes with the most features each (10,000; ~600 kB encoded) are
// ~7.2 MB, more than a default client accepts in one message. Asked for 100
// per page, the service sends pages under 3 MiB, each with at least one
// keyframe, and the tokens walk through every keyframe exactly once, in id
// order, equal to what was written.
TEST_F(MapServiceKeyframesTest, PagesAreCutBySizeAndTheTokenContinues) {
  Start({});
  std::vector<v1::Keyframe> written;
  size_t total_bytes = 0;
  for (int64_t id = 1; id <= 12; ++id) {
    written.push_back(VisualKeyframe(id, 10000));
    written.back().set_name(absl::StrCat("maps/office/keyframes/", id));
    total_bytes += written.back().ByteSizeLong();
  }
  ASSERT_GT(total_bytes, size_t{4} << 20);  // one page of all would not fit
  for (size_t begin = 0; begin < written.size(); begin += 3) {
    std::vector<v1::Keyframe> batch(written.begin() + begin, written.begin() + begin + 3);
    for (v1::Keyframe& k : batch) k.clear_name();
    const grpc::Status s = Put(batch);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  for (int page_size : {100, 0}) {
    SCOPED_TRACE(absl::StrCat("page_size ", page_size));
    const std::vector<v1::ListKeyframesResponse> pages = Pages(page_size);
    std::vector<v1::Keyframe> listed;
    for (const v1::ListKeyframesResponse& page : pages) {
      EXPECT_LE(page.ByteSizeLong(), MapServiceOptions{}.max_keyframe_page_bytes);
      EXPECT_GE(page.keyframes_size(), 1);
      listed.insert(listed.end(), page.keyframes().begin(), page.keyframes().end());
    }
    EXPECT_GE(pages.size(), 3u);
    std::printf("page_size %d: %zu keyframes (%zu bytes) in %zu pages:", page_size, listed.size(),
                total_bytes, pages.size());
    for (const v1::ListKeyframesResponse& page : pages) {
      std::printf(" %d kf/%zu B", page.keyframes_size(), page.ByteSizeLong());
    }
    std::printf("\n");
    ASSERT_EQ(listed.size(), written.size());
    for (size_t i = 0; i < listed.size(); ++i) {
      EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(listed[i], written[i]))
          << "keyframe " << written[i].keyframe_id();
    }
  }
  EXPECT_EQ(GetMap().keyframe_count(), 12);
  EXPECT_EQ(GetMap().visual_keyframe_count(), 12);
}

// The control: with a budget too large to cut anything (pages limited by
// count only, as before), the same kind of map cannot be read through a
// default channel at all.
TEST_F(MapServiceKeyframesTest, WithoutTheSizeCutADefaultClientCannotReadThePage) {
  MapServiceOptions options;
  options.max_keyframe_page_bytes = 64u << 20;
  Start(options);
  for (int64_t id = 1; id <= 7; ++id) ASSERT_TRUE(Put({VisualKeyframe(id, 10000)}).ok());
  v1::ListKeyframesRequest request;
  request.set_parent("maps/office");
  request.set_page_size(100);
  v1::ListKeyframesResponse response;
  const grpc::Status s = Call(&v1::MapService::Stub::ListKeyframes, request, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
}

// A keyframe larger than the page budget is still sent, one per page.
TEST_F(MapServiceKeyframesTest, AKeyframeLargerThanTheBudgetIsSentAlone) {
  MapServiceOptions options;
  options.max_keyframe_page_bytes = 64 << 10;
  Start(options);
  std::vector<v1::Keyframe> written;
  for (int64_t id = 1; id <= 3; ++id) written.push_back(VisualKeyframe(id, 2000));  // ~130 kB
  ASSERT_GT(written[0].ByteSizeLong(), options.max_keyframe_page_bytes);
  ASSERT_TRUE(Put(written).ok());
  const std::vector<v1::ListKeyframesResponse> pages = Pages(100);
  ASSERT_EQ(pages.size(), 3u);
  for (size_t i = 0; i < pages.size(); ++i) {
    ASSERT_EQ(pages[i].keyframes_size(), 1);
    EXPECT_EQ(pages[i].keyframes(0).keyframe_id(), static_cast<int64_t>(i + 1));
    EXPECT_EQ(pages[i].keyframes(0).features_size(), 2000);
  }
  EXPECT_TRUE(pages.back().next_page_token().empty());
}

// Intrinsics round-trip; bad ones are INVALID_ARGUMENT naming the field and
// store nothing; a laser keyframe (no features) is not a visual one.
TEST_F(MapServiceKeyframesTest, CameraIntrinsicsRoundTripAndBadOnesNameTheField) {
  Start({});
  v1::Keyframe visual = VisualKeyframe(1, 5);
  visual.mutable_camera()->add_distortion(-0.25);
  for (int i = 0; i < 4; ++i) visual.mutable_camera()->add_distortion(0.001 * i);
  v1::Keyframe laser;
  laser.set_keyframe_id(2);
  laser.mutable_pose()->mutable_orientation()->set_w(1.0);
  ASSERT_TRUE(Put({visual, laser}).ok());
  std::vector<v1::ListKeyframesResponse> pages = Pages(10);
  ASSERT_EQ(pages.size(), 1u);
  ASSERT_EQ(pages[0].keyframes_size(), 2);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(pages[0].keyframes(0).camera(),
                                                                 visual.camera()));
  EXPECT_FALSE(pages[0].keyframes(1).has_camera());
  EXPECT_EQ(GetMap().visual_keyframe_count(), 1);
  const std::string before = pages[0].SerializeAsString();

  struct Case {
    const char* field;
    void (*spoil)(v1::KeyframeCamera*);
  };
  const Case cases[] = {
      {"keyframes[0].camera.fx_px", [](v1::KeyframeCamera* c) { c->set_fx_px(0); }},
      {"keyframes[0].camera.width_px", [](v1::KeyframeCamera* c) { c->set_width_px(0); }},
      {"keyframes[0].camera.cy_px", [](v1::KeyframeCamera* c) { c->set_cy_px(NAN); }},
      {"keyframes[0].camera.distortion", [](v1::KeyframeCamera* c) { c->add_distortion(0.1); }},
  };
  for (const Case& c : cases) {
    v1::Keyframe bad = VisualKeyframe(3, 5);
    c.spoil(bad.mutable_camera());
    const grpc::Status s = Put({bad});
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.field;
    EXPECT_THAT(s.error_message(), HasSubstr(c.field));
  }
  pages = Pages(10);
  ASSERT_EQ(pages.size(), 1u);
  EXPECT_EQ(pages[0].SerializeAsString(), before);  // nothing stored or changed
  EXPECT_EQ(GetMap().keyframe_count(), 2);
  EXPECT_EQ(GetMap().visual_keyframe_count(), 1);
}

TEST(MapServiceOptionsTest, PageBudgetIsValidated) {
  MapServiceOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.max_keyframe_page_bytes = 100;
  EXPECT_THAT(std::string(options.Validate().message()), HasSubstr("max_keyframe_page_bytes"));
}

}  // namespace
}  // namespace signmap::map_service
