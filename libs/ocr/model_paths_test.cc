#include "libs/ocr/model_paths.h"

#include <cstdlib>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/ocr/db_detector.h"
#include "libs/ocr/ppocr_recognizer.h"

namespace signmap::ocr {
namespace {

using ::testing::HasSubstr;

// A fresh folder under the build tree for files this test writes.
std::string TempDir(const std::string& name) {
  const std::string dir = std::string(SIGNMAP_BINARY_DIR) + "/test_tmp/ocr_" + name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  return dir;
}

class EnvGuard {
 public:
  explicit EnvGuard(const char* name) : name_(name) {
    const char* v = std::getenv(name);
    had_ = v != nullptr;
    if (had_) old_ = v;
  }
  ~EnvGuard() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

TEST(ModelPathsTest, ResolveModelDirPrecedence) {
  EnvGuard env(kModelDirEnv);
  EnvGuard home("HOME");
  setenv("HOME", "/home/robot", 1);
  unsetenv(kModelDirEnv);
  EXPECT_EQ(ResolveModelDir(), "/home/robot/.cache/signmap/models");
  setenv(kModelDirEnv, "", 1);
  EXPECT_EQ(ResolveModelDir(), "/home/robot/.cache/signmap/models");
  setenv(kModelDirEnv, "/opt/models", 1);
  EXPECT_EQ(ResolveModelDir(), "/opt/models");
  EXPECT_EQ(ResolveModelDir("/flag/dir"), "/flag/dir");
}

TEST(ModelPathsTest, JoinAndFileNames) {
  EXPECT_EQ(JoinModelPath("/a", "b.onnx"), "/a/b.onnx");
  EXPECT_EQ(JoinModelPath("/a/", "b.onnx"), "/a/b.onnx");
  EXPECT_EQ(PpocrRecModelFile(320), "ppocr_rec_v4_w320.onnx");
  EXPECT_THAT(
      PpocrModelFiles({160}),
      ::testing::ElementsAre("ppocr_det_v4.onnx", "ppocr_keys_v1.txt", "ppocr_rec_v4_w160.onnx"));
}

TEST(ModelPathsTest, MissingFilesAreNotFoundWithASetupHint) {
  const std::string dir = TempDir("missing");
  const absl::Status s = CheckModelFile(dir + "/ppocr_det_v4.onnx");
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr(dir + "/ppocr_det_v4.onnx"));
  EXPECT_THAT(s.message(), HasSubstr("scripts/setup.sh"));
  EXPECT_EQ(CheckModelFile(dir).code(), absl::StatusCode::kNotFound);  // a folder is no file

  const absl::Status all = ValidateModelDir(dir, PpocrModelFiles({160, 320}));
  EXPECT_EQ(all.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(all.message(), HasSubstr("ppocr_keys_v1.txt"));
  EXPECT_THAT(all.message(), HasSubstr("ppocr_rec_v4_w320.onnx"));
}

TEST(ModelPathsTest, EnginesReportMissingModels) {
  const std::string dir = TempDir("engines_missing");
  auto det = DbDetector::Create(dir + "/ppocr_det_v4.onnx");
  EXPECT_EQ(det.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(det.status().message(), HasSubstr("ppocr_det_v4.onnx"));
  EXPECT_THAT(det.status().message(), HasSubstr("scripts/setup.sh"));
  auto rec = PpocrRecognizer::Create(dir);
  EXPECT_EQ(rec.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(rec.status().message(), HasSubstr("ppocr_rec_v4_w640.onnx"));
}

TEST(ModelPathsTest, CorruptModelsAreFailedPrecondition) {
  const std::string dir = TempDir("corrupt");
  for (const std::string& f : PpocrModelFiles({160})) {
    std::ofstream(dir + "/" + f) << "this is not an ONNX model\n";
  }
  auto det = DbDetector::Create(dir + "/ppocr_det_v4.onnx");
  EXPECT_EQ(det.status().code(), absl::StatusCode::kFailedPrecondition) << det.status();
  EXPECT_THAT(det.status().message(), HasSubstr("ppocr_det_v4.onnx"));
  PpocrRecognizerOptions options;
  options.model_widths_px = {160};
  auto rec = PpocrRecognizer::Create(dir, options);
  EXPECT_EQ(rec.status().code(), absl::StatusCode::kFailedPrecondition) << rec.status();
  EXPECT_THAT(rec.status().message(), HasSubstr("ppocr_rec_v4_w160.onnx"));
}

TEST(ModelPathsTest, BadOptionsAreInvalidArgument) {
  DbDetectorOptions det;
  det.post_process.binary_threshold = 1.5f;
  EXPECT_EQ(DbDetector::Create("/nonexistent.onnx", det).status().code(),
            absl::StatusCode::kInvalidArgument);
  PpocrRecognizerOptions rec;
  rec.model_widths_px = {100};  // not a multiple of 8
  EXPECT_EQ(PpocrRecognizer::Create("/nonexistent", rec).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::ocr
