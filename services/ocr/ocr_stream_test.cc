// OcrService.StreamReadSigns in-process on a ServiceHost (127.0.0.1,
// OS-chosen port) over a real channel. Real engines (DB detector, PP-OCR;
// needs scripts/setup.sh) read simulator doorplate frames of hotel5 against
// the world's ground truth; fake slow engines show per-frame admission
// control, flow control and cancellation.
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/ocr/fake_engines.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"
#include "libs/sim/viewpoints.h"
#include "services/ocr/ocr_service.h"
#include "services/ocr/test_server.h"

namespace signmap::ocr_service {
namespace {

using ::testing::StartsWith;
using Server = testing::TestServer;

std::chrono::system_clock::time_point In(int ms) {
  return std::chrono::system_clock::now() + std::chrono::milliseconds(ms);
}

std::string Encode(const cv::Mat& bgr, const char* ext) {
  std::vector<uchar> buf;
  cv::imencode(ext, bgr, buf);
  return std::string(buf.begin(), buf.end());
}

// What came back on one stream.
struct StreamOutcome {
  std::vector<v1::StreamReadSignsResponse> responses;  // in arrival order
  grpc::Status status;
  double first_response_ms = -1;  // from the first write
};

// Opens a stream, writes `frames` (ids as given) as fast as the transport
// takes them while a second thread reads the responses, half-closes and
// waits for the end. `cancel_after_ms` >= 0 cancels the call then.
StreamOutcome RunStream(v1::OcrService::Stub& stub,
                        const std::vector<v1::StreamReadSignsRequest>& frames, int deadline_ms,
                        int cancel_after_ms = -1) {
  grpc::ClientContext context;
  context.set_deadline(In(deadline_ms));
  auto stream = stub.StreamReadSigns(&context);
  StreamOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  std::thread reader([&] {
    v1::StreamReadSignsResponse response;
    while (stream->Read(&response)) {
      if (out.responses.empty()) {
        out.first_response_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
      }
      out.responses.push_back(response);
    }
  });
  for (const auto& frame : frames) {
    if (!stream->Write(frame)) break;
  }
  if (cancel_after_ms >= 0) {
    std::this_thread::sleep_until(t0 + std::chrono::milliseconds(cancel_after_ms));
    context.TryCancel();
  } else {
    stream->WritesDone();
  }
  reader.join();
  out.status = stream->Finish();
  return out;
}

// The responses by request id; each id must come exactly once.
std::map<uint64_t, v1::StreamReadSignsResponse> ById(const StreamOutcome& outcome) {
  std::map<uint64_t, v1::StreamReadSignsResponse> by_id;
  for (const auto& r : outcome.responses) {
    EXPECT_TRUE(by_id.emplace(r.request_id(), r).second) << "id " << r.request_id() << " twice";
  }
  return by_id;
}

std::string AllText(const v1::ReadSignsResponse& read) {
  std::string text;
  for (const auto& block : read.blocks()) {
    for (const auto& line : block.lines()) text += line.text() + " ";
  }
  return text;
}

// A hotel5 door-area frame in front of a door's plate, with its room number.
struct DoorFrame {
  std::string jpeg;
  std::string room;  // digits of the plate's first line (ground truth)
};

std::vector<DoorFrame> RenderHotelDoorFrames(int count) {
  std::vector<DoorFrame> frames;
  auto world = sim::BuiltinWorld("hotel5");
  EXPECT_TRUE(world.ok()) << world.status();
  if (!world.ok()) return frames;
  sim::CameraOptions options;
  options.difficulty = sim::Difficulty::kEasy;
  auto renderer = sim::CameraRenderer::Create(*world, options);
  EXPECT_TRUE(renderer.ok()) << renderer.status();
  if (!renderer.ok()) return frames;
  for (const sim::Door& door : world->doors) {
    if (static_cast<int>(frames.size()) == count) break;
    if (!door.plate || door.plate->lines.empty()) continue;
    sim::CameraMount mount;
    auto view = sim::ViewpointForPlate(*world, door.id, mount, 0.8);
    if (!view.ok()) continue;
    mount.pan_rad = view->pan_rad;
    mount.tilt_rad = view->tilt_rad;
    const sim::RenderedView rendered = (*renderer)->Render(view->T_map_base, mount, frames.size());
    DoorFrame frame;
    frame.jpeg = Encode(rendered.bgr, ".jpg");
    for (char c : door.plate->lines.front()) {
      if (c >= '0' && c <= '9') frame.room += c;
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

v1::StreamReadSignsRequest Frame(uint64_t id, const std::string& content) {
  v1::StreamReadSignsRequest request;
  request.set_request_id(id);
  request.mutable_read()->mutable_image()->set_content(content);
  request.mutable_read()->mutable_options()->set_digits_only(true);
  return request;
}

class OcrStreamTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ocr::EngineSetOptions engines;
    engines.model_dir = ocr::ResolveModelDir();
    engines.detectors = {"db"};
    engines.recognizers = {"ppocr"};
    ocr::EnginePoolOptions options;
    options.workers = 2;
    auto pool = ocr::EnginePool::Create(
        options, [&](int) -> absl::StatusOr<std::unique_ptr<ocr::OcrPipeline>> {
          auto e = ocr::CreateEngines(engines);
          if (!e.ok()) return e.status();
          ocr::PipelineOptions pipeline;
          pipeline.default_detector = "db";
          pipeline.default_recognizer = "ppocr";
          return ocr::OcrPipeline::Create(std::move(*e), pipeline);
        });
    ASSERT_TRUE(pool.ok()) << "run scripts/setup.sh: " << pool.status();
    server_ = new Server(std::move(*pool));
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(server_, nullptr); }

  static inline Server* server_ = nullptr;
};

TEST_F(OcrStreamTest, ReadsTheRoomNumbersOfDoorplateFramesByRequestId) {
  const std::vector<DoorFrame> doors = RenderHotelDoorFrames(6);
  ASSERT_EQ(doors.size(), 6u);
  std::vector<v1::StreamReadSignsRequest> frames;
  for (size_t i = 0; i < doors.size(); ++i) frames.push_back(Frame(1000 + i, doors[i].jpeg));
  const StreamOutcome outcome = RunStream(server_->stub(), frames, 60000);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const auto by_id = ById(outcome);
  ASSERT_EQ(by_id.size(), doors.size());
  size_t i = 0;
  for (const auto& [id, response] : by_id) {  // ascending ids = the order sent
    EXPECT_EQ(id, 1000 + i);
    ASSERT_TRUE(response.has_read()) << id << ": " << response.error().message();
    EXPECT_THAT(AllText(response.read()), ::testing::HasSubstr(doors[i].room)) << "id " << id;
    EXPECT_EQ(response.read().image_width_px(), 640u);
    EXPECT_EQ(response.read().recognizer_engine(), "ppocr_v4_ctc");
    EXPECT_GE(response.read().timings().total_ms(), response.read().timings().detect_ms());
    ++i;
  }
}

TEST_F(OcrStreamTest, BadFramesFailAloneAndTheStreamGoesOn) {
  const std::vector<DoorFrame> doors = RenderHotelDoorFrames(2);
  ASSERT_EQ(doors.size(), 2u);
  std::vector<v1::StreamReadSignsRequest> frames;
  frames.push_back(Frame(1, doors[0].jpeg));
  frames.push_back(Frame(2, "garbage bytes, not an image"));
  frames.push_back(Frame(3, doors[0].jpeg.substr(0, doors[0].jpeg.size() / 2)));
  v1::StreamReadSignsRequest missing;
  missing.set_request_id(4);
  frames.push_back(missing);
  frames.push_back(Frame(5, doors[1].jpeg));
  frames.back().mutable_read()->mutable_options()->set_detector("east");
  frames.push_back(Frame(6, doors[1].jpeg));
  const StreamOutcome outcome = RunStream(server_->stub(), frames, 30000);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const auto by_id = ById(outcome);
  ASSERT_EQ(by_id.size(), 6u);
  ASSERT_TRUE(by_id.at(1).has_read());
  EXPECT_THAT(AllText(by_id.at(1).read()), ::testing::HasSubstr(doors[0].room));
  ASSERT_TRUE(by_id.at(6).has_read());
  EXPECT_THAT(AllText(by_id.at(6).read()), ::testing::HasSubstr(doors[1].room));
  const std::map<uint64_t, std::string> expected = {
      {2, "read.image.content: not a decodable JPEG or PNG"},
      {3, "read.image.content: truncated JPEG"},
      {4, "read: required"},
      {5, "read.options.detector: unknown detector \"east\""}};
  for (const auto& [id, prefix] : expected) {
    ASSERT_TRUE(by_id.at(id).has_error()) << id;
    EXPECT_EQ(by_id.at(id).error().code(), grpc::StatusCode::INVALID_ARGUMENT) << id;
    EXPECT_THAT(by_id.at(id).error().message(), StartsWith(prefix)) << id;
  }
}

// ---------------------------------------------------------------- fake engines

// One worker; detection `detect_ms`, `lines` lines of `recognize_ms` each.
std::unique_ptr<ocr::EnginePool> FakePool(int queue_capacity, int detect_ms, int lines,
                                          int recognize_ms, ocr::testing::FakeCounters* counters) {
  std::vector<ocr::TextRegion> regions;
  for (int i = 0; i < lines; ++i) {
    regions.push_back({ocr::testing::RectQuad(10, 10 + 10 * i, 60, 8), 0.9f});
  }
  ocr::EnginePoolOptions options;
  options.workers = 1;
  options.queue_capacity = queue_capacity;
  return std::move(
             ocr::EnginePool::Create(options,
                                     [&](int) {
                                       return absl::StatusOr<std::unique_ptr<ocr::OcrPipeline>>(
                                           ocr::testing::MakeFakePipeline(regions, detect_ms,
                                                                          recognize_ms, counters));
                                     }))
      .value();
}

std::vector<v1::StreamReadSignsRequest> GrayFrames(int count) {
  const std::string png = Encode(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(200)), ".png");
  std::vector<v1::StreamReadSignsRequest> frames;
  for (int i = 0; i < count; ++i) frames.push_back(Frame(i, png));
  return frames;
}

OcrServiceOptions StreamWindow(int max_in_flight) {
  OcrServiceOptions options;
  options.max_stream_in_flight = max_in_flight;
  return options;
}

// 1 worker + 1 queue slot, 4 frames in flight allowed: of 6 frames sent at
// once, the first two run and the others are refused at once, each in its
// own response, and the stream still ends OK.
TEST(OcrStreamLoadTest, FullPoolIsResourceExhaustedPerFrame) {
  ocr::testing::FakeCounters counters;
  Server server(FakePool(1, 200, 2, 20, &counters), StreamWindow(4));
  const StreamOutcome outcome = RunStream(server.stub(), GrayFrames(6), 20000);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const auto by_id = ById(outcome);
  ASSERT_EQ(by_id.size(), 6u);
  int read = 0, exhausted = 0;
  for (const auto& [id, response] : by_id) {
    if (response.has_read()) {
      ++read;
      EXPECT_THAT(AllText(response.read()), ::testing::HasSubstr("42")) << id;
    } else {
      EXPECT_EQ(response.error().code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
          << id << ": " << response.error().message();
      EXPECT_THAT(response.error().message(), ::testing::HasSubstr("queue is full"));
      ++exhausted;
    }
  }
  EXPECT_EQ(read, 2);
  EXPECT_EQ(exhausted, 4);
  EXPECT_TRUE(by_id.at(0).has_read());
  // Refusals come at once, long before the first frame's 240 ms of work.
  ASSERT_FALSE(outcome.responses.empty());
  EXPECT_TRUE(outcome.responses.front().has_error());
  EXPECT_LT(outcome.first_response_ms, 200.0);
  EXPECT_EQ(counters.detect_calls.load(), 2);
}

// The same pool with 2 frames in flight per stream: the server reads the
// next frame only when one was answered, so a burst never overfills the
// queue and every frame is read.
TEST(OcrStreamLoadTest, FlowControlKeepsAtMostNFramesPending) {
  ocr::testing::FakeCounters counters;
  Server server(FakePool(2, 60, 2, 20, &counters), StreamWindow(2));
  const StreamOutcome outcome = RunStream(server.stub(), GrayFrames(8), 20000);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const auto by_id = ById(outcome);
  ASSERT_EQ(by_id.size(), 8u);
  for (const auto& [id, response] : by_id) {
    EXPECT_TRUE(response.has_read()) << id << ": " << response.error().message();
  }
  EXPECT_EQ(counters.detect_calls.load(), 8);
  v1::ListEnginesResponse engines;
  grpc::ClientContext context;
  context.set_deadline(In(2000));
  ASSERT_TRUE(server.stub().ListEngines(&context, {}, &engines).ok());
  EXPECT_EQ(engines.max_stream_in_flight(), 2u);
}

// A frame that reuses the request_id of a frame still pending is refused
// alone (its answer could not be told apart); the pending frame and the
// others are read, and once a frame was answered its id may come again.
TEST(OcrStreamLoadTest, DuplicateIdOfAPendingFrameIsRefused) {
  ocr::testing::FakeCounters counters;
  Server server(FakePool(4, 200, 1, 10, &counters), StreamWindow(4));
  std::vector<v1::StreamReadSignsRequest> frames = GrayFrames(3);  // ids 0, 1, 2
  frames[1].set_request_id(0);
  const StreamOutcome outcome = RunStream(server.stub(), frames, 20000);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_EQ(outcome.responses.size(), 3u);
  int reads_of_0 = 0, refused = 0, reads_of_2 = 0;
  for (const auto& r : outcome.responses) {
    if (r.has_error()) {
      EXPECT_EQ(r.request_id(), 0u);
      EXPECT_EQ(r.error().code(), grpc::StatusCode::INVALID_ARGUMENT);
      EXPECT_EQ(r.error().message(), "request_id: duplicate of a pending frame");
      ++refused;
    } else {
      (r.request_id() == 0 ? reads_of_0 : reads_of_2) += 1;
      EXPECT_THAT(AllText(r.read()), ::testing::HasSubstr("42")) << r.request_id();
    }
  }
  EXPECT_EQ(reads_of_0, 1);
  EXPECT_EQ(refused, 1);
  EXPECT_EQ(reads_of_2, 1);
  EXPECT_EQ(counters.detect_calls.load(), 2);
  // The refusal comes at once, before the pending frame's 200 ms of work.
  EXPECT_TRUE(outcome.responses.front().has_error());

  // Answered ids are free again: with one frame in flight, every frame
  // waits for the previous answer, so the same id may be used throughout.
  Server serial(FakePool(4, 20, 1, 10, &counters), StreamWindow(1));
  std::vector<v1::StreamReadSignsRequest> same = GrayFrames(3);
  for (auto& f : same) f.set_request_id(9);
  const StreamOutcome again = RunStream(serial.stub(), same, 20000);
  ASSERT_TRUE(again.status.ok()) << again.status.error_message();
  ASSERT_EQ(again.responses.size(), 3u);
  for (const auto& r : again.responses) {
    EXPECT_TRUE(r.has_read()) << r.error().message();
  }
}

// Frames of 300 ms detection + 20 x 30 ms lines; cancelling 400 ms in stops
// the running frame within a line or two and never starts the queued ones;
// the server then serves new streams.
TEST(OcrStreamLoadTest, CancellationEndsTheStreamAndStopsItsWork) {
  ocr::testing::FakeCounters counters;
  Server server(FakePool(4, 300, 20, 30, &counters), StreamWindow(4));
  const auto t0 = std::chrono::steady_clock::now();
  const StreamOutcome outcome = RunStream(server.stub(), GrayFrames(3), 20000, 400);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_LT(ms, 1500.0);
  EXPECT_TRUE(outcome.responses.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int recognized = counters.recognize_calls.load();
  EXPECT_LT(recognized, 10) << "work continued after cancellation";
  EXPECT_EQ(counters.detect_calls.load(), 1) << "queued frames of a cancelled stream ran";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(counters.recognize_calls.load(), recognized);

  // The stream's deadline ends it the same way.
  const StreamOutcome late = RunStream(server.stub(), GrayFrames(2), 500);
  EXPECT_EQ(late.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(counters.detect_calls.load(), 2);
  EXPECT_LT(counters.recognize_calls.load() - recognized, 10);

  // Still serving.
  const StreamOutcome next = RunStream(server.stub(), GrayFrames(1), 20000);
  EXPECT_TRUE(next.status.ok()) << next.status.error_message();
  ASSERT_EQ(next.responses.size(), 1u);
  EXPECT_TRUE(next.responses[0].has_read());
}

}  // namespace
}  // namespace signmap::ocr_service
