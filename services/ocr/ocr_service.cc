#include "services/ocr/ocr_service.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "services/ocr/conversions.h"

namespace signmap::ocr_service {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// A request image decoded and its options checked: everything a job needs,
// owned (the job may outlive a handler that gave up).
struct Prepared {
  cv::Mat bgr;
  ocr::ReadOptions options;
  double decode_ms = 0.0;
};

// A pipeline result with the time it waited in the queue.
template <typename R>
struct Queued {
  R result;
  double queue_ms = 0.0;
};

absl::StatusOr<Prepared> Prepare(const v1::Image* image, const v1::ReadOptions& options,
                                 const std::string& prefix, const ocr::DecodeLimits& limits,
                                 const ocr::OcrPipeline& pipeline, bool check_detector,
                                 bool check_recognizer) {
  const auto t0 = Clock::now();
  const std::string image_field = absl::StrCat(prefix, "image");
  if (image == nullptr) return absl::InvalidArgumentError(image_field + ": required");
  auto input = FromProto(*image, image_field);
  if (!input.ok()) return input.status();
  auto read_options = FromProto(options, absl::StrCat(prefix, "options"));
  if (!read_options.ok()) return read_options.status();
  auto bgr = ocr::DecodeImage(*input, limits, image_field);
  if (!bgr.ok()) return bgr.status();
  Prepared p;
  p.bgr = std::move(*bgr);
  p.options = std::move(*read_options);
  absl::Status valid =
      pipeline.ValidateReadOptions(p.options, p.bgr.size(), check_detector, check_recognizer);
  if (!valid.ok()) {
    // The pipeline names "options.<field>"; prefix it for batch entries.
    return prefix.empty() ? valid
                          : absl::Status(valid.code(), absl::StrCat(prefix, valid.message()));
  }
  p.decode_ms = MsSince(t0);
  return p;
}

void FillReadResponse(const Queued<ocr::ReadResult>& read, const Prepared& p, double total_ms,
                      v1::ReadSignsResponse* response) {
  for (const ocr::Block& block : read.result.blocks) ToProto(block, response->add_blocks());
  response->set_detector_engine(read.result.detector_engine);
  response->set_recognizer_engine(read.result.recognizer_engine);
  response->set_image_width_px(p.bgr.cols);
  response->set_image_height_px(p.bgr.rows);
  ToProto(read.result.timings, p.decode_ms, read.queue_ms, total_ms, response->mutable_timings());
}

// The job of one ReadSigns: owns its image and options.
std::function<absl::StatusOr<Queued<ocr::ReadResult>>(const ocr::OcrPipeline&,
                                                      const ocr::JobControl&)>
ReadJob(const Prepared& p) {
  return [bgr = p.bgr, options = p.options](const ocr::OcrPipeline& pipeline,
                                            const ocr::JobControl& control)
             -> absl::StatusOr<Queued<ocr::ReadResult>> {
    auto result = pipeline.ReadSigns(bgr, options, control.AsStopCheck());
    if (!result.ok()) return result.status();
    return Queued<ocr::ReadResult>{std::move(*result), control.queue_ms()};
  };
}

}  // namespace

absl::Status OcrServiceOptions::Validate() const {
  if (absl::Status s = decode.Validate(); !s.ok()) return s;
  if (max_batch_size < 1 || max_batch_size > 256) {
    return absl::InvalidArgumentError("max_batch_size must be in [1, 256]");
  }
  if (max_call_duration <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("max_call_duration must be > 0");
  }
  return absl::OkStatus();
}

OcrServiceImpl::OcrServiceImpl(ocr::EnginePool* pool, const OcrServiceOptions& options)
    : pool_(pool), options_(options) {}

absl::Time OcrServiceImpl::CapDeadline(absl::Time deadline) const {
  return std::min(deadline, absl::Now() + options_.max_call_duration);
}

CallInfo OcrServiceImpl::FromContext(const grpc::ServerContext& context) const {
  CallInfo call;
  // A call without a deadline reports time_point::max(); CapDeadline bounds it.
  const auto deadline = context.deadline();
  call.deadline = deadline == std::chrono::system_clock::time_point::max()
                      ? absl::InfiniteFuture()
                      : absl::FromChrono(deadline);
  const grpc::ServerContext* ctx = &context;
  call.cancelled = [ctx] { return ctx->IsCancelled(); };
  return call;
}

absl::Status OcrServiceImpl::ReadSignsCall(const v1::ReadSignsRequest& request,
                                           const CallInfo& call,
                                           v1::ReadSignsResponse* response) const {
  const auto t0 = Clock::now();
  auto prepared = Prepare(request.has_image() ? &request.image() : nullptr, request.options(), "",
                          options_.decode, pool_->any_pipeline(), true, true);
  if (!prepared.ok()) return prepared.status();
  auto read = pool_->Run<Queued<ocr::ReadResult>>(ReadJob(*prepared), CapDeadline(call.deadline),
                                                  call.cancelled);
  if (!read.ok()) return read.status();
  FillReadResponse(*read, *prepared, MsSince(t0), response);
  return absl::OkStatus();
}

absl::Status OcrServiceImpl::BatchReadSignsCall(const v1::BatchReadSignsRequest& request,
                                                const CallInfo& call,
                                                v1::BatchReadSignsResponse* response) const {
  const auto t0 = Clock::now();
  if (request.requests_size() == 0) {
    return absl::InvalidArgumentError("requests: at least one request is needed");
  }
  if (request.requests_size() > options_.max_batch_size) {
    return absl::InvalidArgumentError(absl::StrCat("requests: ", request.requests_size(),
                                                   " requests exceed the limit of ",
                                                   options_.max_batch_size));
  }
  std::vector<Prepared> prepared;
  std::vector<std::function<absl::StatusOr<Queued<ocr::ReadResult>>(const ocr::OcrPipeline&,
                                                                    const ocr::JobControl&)>>
      jobs;
  for (int i = 0; i < request.requests_size(); ++i) {
    const v1::ReadSignsRequest& r = request.requests(i);
    auto p = Prepare(r.has_image() ? &r.image() : nullptr, r.options(),
                     absl::StrCat("requests[", i, "]."), options_.decode, pool_->any_pipeline(),
                     true, true);
    if (!p.ok()) return p.status();
    jobs.push_back(ReadJob(*p));
    prepared.push_back(std::move(*p));
  }
  auto reads = pool_->RunAll<Queued<ocr::ReadResult>>(std::move(jobs), CapDeadline(call.deadline),
                                                      call.cancelled);
  if (!reads.ok()) return reads.status();
  const double total_ms = MsSince(t0);
  for (size_t i = 0; i < reads->size(); ++i) {
    FillReadResponse((*reads)[i], prepared[i], total_ms, response->add_responses());
  }
  return absl::OkStatus();
}

absl::Status OcrServiceImpl::DetectTextCall(const v1::DetectTextRequest& request,
                                            const CallInfo& call,
                                            v1::DetectTextResponse* response) const {
  const auto t0 = Clock::now();
  auto p = Prepare(request.has_image() ? &request.image() : nullptr, request.options(), "",
                   options_.decode, pool_->any_pipeline(), true, false);
  if (!p.ok()) return p.status();
  auto detected = pool_->Run<Queued<ocr::DetectResult>>(
      [bgr = p->bgr, options = p->options](const ocr::OcrPipeline& pipeline,
                                           const ocr::JobControl& control)
          -> absl::StatusOr<Queued<ocr::DetectResult>> {
        auto result = pipeline.Detect(bgr, options, control.AsStopCheck());
        if (!result.ok()) return result.status();
        return Queued<ocr::DetectResult>{std::move(*result), control.queue_ms()};
      },
      CapDeadline(call.deadline), call.cancelled);
  if (!detected.ok()) return detected.status();
  for (const ocr::TextRegion& region : detected->result.regions) {
    v1::DetectedRegion* out = response->add_regions();
    ToProto(region.quad_px, out->mutable_bounding_quad());
    out->set_score(region.score);
  }
  response->set_detector_engine(detected->result.detector_engine);
  ToProto(detected->result.timings, p->decode_ms, detected->queue_ms, MsSince(t0),
          response->mutable_timings());
  return absl::OkStatus();
}

absl::Status OcrServiceImpl::RecognizeTextCall(const v1::RecognizeTextRequest& request,
                                               const CallInfo& call,
                                               v1::RecognizeTextResponse* response) const {
  const auto t0 = Clock::now();
  auto p = Prepare(request.has_image() ? &request.image() : nullptr, request.options(), "",
                   options_.decode, pool_->any_pipeline(), false, true);
  if (!p.ok()) return p.status();
  if (request.regions_size() == 0) {
    return absl::InvalidArgumentError("regions: at least one region is needed");
  }
  const int max_regions = pool_->any_pipeline().options().max_given_regions;
  if (request.regions_size() > max_regions) {
    return absl::InvalidArgumentError(absl::StrCat("regions: ", request.regions_size(),
                                                   " regions exceed the limit of ", max_regions));
  }
  std::vector<ocr::Quad> quads;
  for (int i = 0; i < request.regions_size(); ++i) {
    auto q = FromProto(request.regions(i), absl::StrCat("regions[", i, "]"));
    if (!q.ok()) return q.status();
    quads.push_back(*q);
  }
  auto read = pool_->Run<Queued<ocr::RecognizeResult>>(
      [bgr = p->bgr, options = p->options, quads](const ocr::OcrPipeline& pipeline,
                                                  const ocr::JobControl& control)
          -> absl::StatusOr<Queued<ocr::RecognizeResult>> {
        auto result = pipeline.RecognizeRegions(bgr, quads, options, control.AsStopCheck());
        if (!result.ok()) return result.status();
        return Queued<ocr::RecognizeResult>{std::move(*result), control.queue_ms()};
      },
      CapDeadline(call.deadline), call.cancelled);
  if (!read.ok()) return read.status();
  for (const ocr::Line& line : read->result.lines) ToProto(line, response->add_lines());
  response->set_recognizer_engine(read->result.recognizer_engine);
  ToProto(read->result.timings, p->decode_ms, read->queue_ms, MsSince(t0),
          response->mutable_timings());
  return absl::OkStatus();
}

grpc::Status OcrServiceImpl::ReadSigns(grpc::ServerContext* context,
                                       const v1::ReadSignsRequest* request,
                                       v1::ReadSignsResponse* response) {
  return ToGrpcStatus(ReadSignsCall(*request, FromContext(*context), response));
}

grpc::Status OcrServiceImpl::DetectText(grpc::ServerContext* context,
                                        const v1::DetectTextRequest* request,
                                        v1::DetectTextResponse* response) {
  return ToGrpcStatus(DetectTextCall(*request, FromContext(*context), response));
}

grpc::Status OcrServiceImpl::RecognizeText(grpc::ServerContext* context,
                                           const v1::RecognizeTextRequest* request,
                                           v1::RecognizeTextResponse* response) {
  return ToGrpcStatus(RecognizeTextCall(*request, FromContext(*context), response));
}

grpc::Status OcrServiceImpl::BatchReadSigns(grpc::ServerContext* context,
                                            const v1::BatchReadSignsRequest* request,
                                            v1::BatchReadSignsResponse* response) {
  return ToGrpcStatus(BatchReadSignsCall(*request, FromContext(*context), response));
}

grpc::Status OcrServiceImpl::ListEngines(grpc::ServerContext*, const v1::ListEnginesRequest*,
                                         v1::ListEnginesResponse* response) {
  const ocr::OcrPipeline& pipeline = pool_->any_pipeline();
  for (const std::string& name : pipeline.detector_names()) response->add_detectors(name);
  for (const std::string& name : pipeline.recognizer_names()) response->add_recognizers(name);
  response->set_default_detector(pipeline.options().default_detector);
  response->set_default_recognizer(pipeline.options().default_recognizer);
  response->set_workers(pool_->workers());
  response->set_queue_capacity(pool_->queue_capacity());
  return grpc::Status::OK;
}

}  // namespace signmap::ocr_service
