// DecodeImage on valid and hostile inputs: every bad input is
// INVALID_ARGUMENT naming the field, never a crash.
#include "libs/ocr/image_decode.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::ocr {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

cv::Mat TestImage() {
  cv::Mat img(48, 64, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 4, y * 5, 100);
  }
  return img;
}

std::string Encode(const cv::Mat& img, const std::string& ext) {
  std::vector<uchar> buf;
  EXPECT_TRUE(cv::imencode(ext, img, buf));
  return std::string(buf.begin(), buf.end());
}

ImageInput Encoded(const std::string& bytes) {
  ImageInput in;
  in.content = bytes;
  return in;
}

void ExpectInvalid(const absl::StatusOr<cv::Mat>& result, const std::string& field_prefix) {
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument) << result.status();
  EXPECT_THAT(std::string(result.status().message()), StartsWith(field_prefix));
}

TEST(ImageDecodeTest, DecodesPngAndJpeg) {
  const cv::Mat img = TestImage();
  auto png = DecodeImage(Encoded(Encode(img, ".png")));
  ASSERT_TRUE(png.ok()) << png.status();
  EXPECT_EQ(cv::norm(*png, img, cv::NORM_INF), 0.0);
  auto jpg = DecodeImage(Encoded(Encode(img, ".jpg")));
  ASSERT_TRUE(jpg.ok()) << jpg.status();
  EXPECT_EQ(jpg->size(), img.size());
  EXPECT_EQ(jpg->type(), CV_8UC3);
  // A grey PNG comes back as BGR.
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  auto g = DecodeImage(Encoded(Encode(grey, ".png")));
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->type(), CV_8UC3);
}

TEST(ImageDecodeTest, PeekReadsHeaderSize) {
  const cv::Mat img = TestImage();
  for (const char* ext : {".png", ".jpg"}) {
    auto info = PeekEncodedImage(Encode(img, ext));
    ASSERT_TRUE(info.ok()) << ext << ": " << info.status();
    EXPECT_EQ(info->width_px, 64);
    EXPECT_EQ(info->height_px, 48);
  }
}

TEST(ImageDecodeTest, GarbageAndEmptyAreInvalid) {
  ExpectInvalid(DecodeImage(Encoded("")), "image.content: empty");
  ExpectInvalid(DecodeImage(Encoded("this is not an image at all")),
                "image.content: not a decodable JPEG or PNG");
  ExpectInvalid(DecodeImage(Encoded(std::string(1000, '\0'))), "image.content");
  // Other formats OpenCV could read (BMP) are refused too.
  ExpectInvalid(DecodeImage(Encoded(Encode(TestImage(), ".bmp"))),
                "image.content: not a decodable JPEG or PNG");
}

TEST(ImageDecodeTest, TruncatedFilesAreInvalid) {
  const std::string png = Encode(TestImage(), ".png");
  const std::string jpg = Encode(TestImage(), ".jpg");
  for (size_t keep : {size_t{8}, size_t{20}, size_t{40}, png.size() / 2, png.size() - 5}) {
    ExpectInvalid(DecodeImage(Encoded(png.substr(0, keep))), "image.content");
  }
  for (size_t keep : {size_t{3}, size_t{30}, jpg.size() / 2, jpg.size() - 2}) {
    ExpectInvalid(DecodeImage(Encoded(jpg.substr(0, keep))), "image.content");
  }
  auto half = DecodeImage(Encoded(jpg.substr(0, jpg.size() / 2)));
  EXPECT_THAT(std::string(half.status().message()), HasSubstr("truncated JPEG"));
}

TEST(ImageDecodeTest, CorruptBodyIsInvalid) {
  std::string png = Encode(TestImage(), ".png");
  for (size_t i = 40; i < png.size() - 20; ++i) png[i] = static_cast<char>(png[i] ^ 0x5A);
  ExpectInvalid(DecodeImage(Encoded(png)), "image.content");
}

TEST(ImageDecodeTest, HugeHeadersAreRefusedBeforeDecoding) {
  std::string png = Encode(TestImage(), ".png");
  // IHDR width/height at bytes 16..23: claim 40000 x 40000.
  const unsigned char big[8] = {0, 0, 0x9C, 0x40, 0, 0, 0x9C, 0x40};
  png.replace(16, 8, reinterpret_cast<const char*>(big), 8);
  auto r = DecodeImage(Encoded(png));
  ExpectInvalid(r, "image.content");
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("40000x40000"));

  std::string jpg = Encode(TestImage(), ".jpg");
  const size_t sof = jpg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  jpg[sof + 5] = jpg[sof + 7] = static_cast<char>(0xFF);  // 65280+ x 65280+
  ExpectInvalid(DecodeImage(Encoded(jpg)), "image.content");

  DecodeLimits small;
  small.max_pixels = 100;
  ExpectInvalid(DecodeImage(Encoded(Encode(TestImage(), ".png")), small), "image.content");
  small = {};
  small.max_bytes = 10;
  ExpectInvalid(DecodeImage(Encoded(Encode(TestImage(), ".png")), small), "image.content");
}

TEST(ImageDecodeTest, RawPixels) {
  const cv::Mat img = TestImage();
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  const std::string bytes(reinterpret_cast<const char*>(rgb.data), rgb.total() * 3);
  ImageInput in;
  in.content = bytes;
  in.encoding = PixelEncoding::kRgb8;
  in.width_px = 64;
  in.height_px = 48;
  auto out = DecodeImage(in);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(cv::norm(*out, img, cv::NORM_INF), 0.0);

  // Padded rows (step 200 > 192) and mono8.
  std::string padded(200 * 47 + 64, '\x7f');
  in.content = padded;
  in.encoding = PixelEncoding::kMono8;
  in.step_bytes = 200;
  out = DecodeImage(in);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->at<cv::Vec3b>(47, 63), cv::Vec3b(0x7f, 0x7f, 0x7f));
}

TEST(ImageDecodeTest, BadRawPixelsNameTheField) {
  const std::string bytes(64 * 48 * 3, '\0');
  ImageInput in;
  in.content = bytes;
  in.encoding = PixelEncoding::kBgr8;
  in.width_px = 0;
  in.height_px = 48;
  ExpectInvalid(DecodeImage(in), "image.width_px: must be > 0");
  in.width_px = 64;
  in.height_px = 0;
  ExpectInvalid(DecodeImage(in), "image.height_px");
  in.height_px = -5;
  ExpectInvalid(DecodeImage(in), "image.height_px");
  in.height_px = 48;
  in.step_bytes = 100;
  ExpectInvalid(DecodeImage(in), "image.step_bytes");
  in.step_bytes = 0;
  in.height_px = 49;
  ExpectInvalid(DecodeImage(in), "image.content: 9216 bytes, expected at least 9408");
  in.width_px = 100000;
  in.height_px = 100000;
  ExpectInvalid(DecodeImage(in), "image.width_px");
  ExpectInvalid(DecodeImage(in, {}, "requests[3].image"), "requests[3].image.width_px");
}

}  // namespace
}  // namespace signmap::ocr
