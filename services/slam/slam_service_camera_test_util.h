// Camera helpers of the slam-service tests on top of the fixture: camera
// descriptions from simulator intrinsics, CameraFrame requests (raw mono8 or
// PNG), the camera trajectory and map-service's map points. Test-only.
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "services/slam/slam_service_test_fixture.h"

namespace signmap::slam_service::testing {

inline v1::CameraDescription CameraDescription(const CameraIntrinsics& k,
                                               const Eigen::Isometry3d& T_base_camera) {
  v1::CameraDescription d;
  d.set_width_px(k.width_px);
  d.set_height_px(k.height_px);
  d.set_fx_px(k.fx);
  d.set_fy_px(k.fy);
  d.set_cx_px(k.cx);
  d.set_cy_px(k.cy);
  Pose3ToProto(T_base_camera, d.mutable_mount());
  return d;
}

inline v1::Image Mono8Image(const cv::Mat& grey) {
  v1::Image image;
  image.set_encoding(v1::PIXEL_ENCODING_MONO8);
  image.set_width_px(grey.cols);
  image.set_height_px(grey.rows);
  const cv::Mat packed = grey.isContinuous() ? grey : grey.clone();
  image.set_content(std::string(reinterpret_cast<const char*>(packed.data), packed.total()));
  return image;
}

inline v1::Image PngImage(const cv::Mat& grey) {
  std::vector<uchar> bytes;
  cv::imencode(".png", grey, bytes);
  v1::Image image;
  image.set_content(std::string(bytes.begin(), bytes.end()));
  return image;
}

inline v1::TrackRequest CameraRequest(int64_t stamp_ns, const v1::Image& image) {
  v1::TrackRequest r;
  *r.mutable_camera_frame()->mutable_stamp() = StampToProto(stamp_ns);
  *r.mutable_camera_frame()->mutable_image() = image;
  return r;
}
inline v1::TrackRequest CameraMono8Request(int64_t stamp_ns, const cv::Mat& grey) {
  return CameraRequest(stamp_ns, Mono8Image(grey));
}
inline v1::TrackRequest CameraPngRequest(int64_t stamp_ns, const cv::Mat& grey) {
  return CameraRequest(stamp_ns, PngImage(grey));
}

// Serialised keyframes and points: "the stored map is unchanged" compares these.
inline std::string Fingerprint(const std::vector<v1::Keyframe>& keyframes,
                               const std::vector<v1::MapPoint>& points) {
  std::string out;
  for (const v1::Keyframe& k : keyframes) out += k.SerializeAsString();
  for (const v1::MapPoint& p : points) out += p.SerializeAsString();
  return out;
}

}  // namespace signmap::slam_service::testing
