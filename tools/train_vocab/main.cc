// signmap-train-vocab: trains a vocabulary tree for ORB descriptors
// (libs/bow/vocabulary_trainer.h) and writes it in the project's binary
// format (libs/bow/vocabulary_io.h).
//
//   signmap-train-vocab --out voc.bowv  SOURCE  [options]
//   SOURCE (one of):
//     --images DIR            every .png/.jpg/.jpeg/.bmp/.pgm in DIR (sorted by name)
//     --tum_rgb FILE          a TUM rgb.txt ("stamp path" lines)
//     --sim_world NAME        simulator frames (libs/sim CameraRenderer) at
//       [--sim_frames N=200]  N poses spread evenly along the world's tour;
//                             NAME may be a comma-separated list (N per world)
//     --from_dbow3 FILE       convert a DBoW3 .yml/.yml.gz vocabulary (no training)
//   options:
//     --k 10 --L 5            branching factor and depth (k^L words at most)
//     --seed 1 --max_iterations 15 --weighting tf-idf|tf|idf|binary
//     --orb iorb|gorb         feature variant (default I-ORB, paper 002)
//     --features 1000         ORB features per image
//     --every 1 --max_images 0   subsample the image list (0 = all)
//
// Measured (one core, RelWithDebInfo, k = 10, L = 5, I-ORB):
//   --sim_world office --sim_frames 200: 192,043 descriptors, extraction 4.5 s
//     CPU (plus rendering), training 1.7 s CPU → 87,140 words, 4.7 MB file;
//   --tum_rgb tum_fr1_rpy/rgb.txt --every 2: 362 images, 179,169 descriptors,
//     extraction 1.4 s CPU, training 1.3 s CPU → 78,476 words, 4.3 MB.
// (Wall times on the shared 2-core host were 3–7× longer under load.)
//
// Prints the image and descriptor counts, extraction and training times
// (wall and CPU of this process, single-threaded), the tree size and the file
// size. Exit 0 on success, 1 on an error (printed), 2 on a usage error.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "libs/bow/sim_frames.h"
#include "libs/bow/vocabulary_io.h"
#include "libs/bow/vocabulary_trainer.h"
#include "libs/common/flag_map.h"
#include "libs/datasets/tum_rgbd.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/vision/orb_extractor.h"

namespace {

namespace bow = signmap::bow;
namespace fs = std::filesystem;
using Flags = std::map<std::string, std::string>;

int Usage() {
  std::fprintf(stderr,
               "usage: signmap-train-vocab --out FILE (--images DIR | --tum_rgb FILE | --sim_world NAME\n"
               "           [--sim_frames N] | --from_dbow3 FILE) [--k 10] [--L 5] [--seed 1]\n"
               "           [--max_iterations 15] [--weighting tf-idf] [--orb iorb|gorb] [--features 1000]\n"
               "           [--every 1] [--max_images 0]\n");
  return 2;
}

bool IntFlag(const Flags& flags, const std::string& name, int* out) {
  auto it = flags.find(name);
  if (it == flags.end()) return true;
  if (absl::SimpleAtoi(it->second, out)) return true;
  std::fprintf(stderr, "--%s: not an integer: %s\n", name.c_str(), it->second.c_str());
  return false;
}

std::string Get(const Flags& flags, const std::string& name, const std::string& def = "") {
  auto it = flags.find(name);
  return it == flags.end() ? def : it->second;
}

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "error: %s\n", s.ToString().c_str());
  return 1;
}

absl::StatusOr<std::vector<std::string>> ImageList(const Flags& flags) {
  std::vector<std::string> paths;
  if (flags.count("images")) {
    const std::string dir = Get(flags, "images");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return absl::NotFoundError(absl::StrCat("--images: not a folder: ", dir));
    for (const auto& e : fs::directory_iterator(dir)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".pgm") {
        paths.push_back(e.path().string());
      }
    }
    std::sort(paths.begin(), paths.end());
  } else {
    auto list = signmap::datasets::ReadTumImageList(Get(flags, "tum_rgb"));
    if (!list.ok()) return list.status();
    for (const auto& e : *list) paths.push_back(e.path);
  }
  int every = 1, max_images = 0;
  if (!IntFlag(flags, "every", &every) || !IntFlag(flags, "max_images", &max_images) || every < 1 ||
      max_images < 0) {
    return absl::InvalidArgumentError("--every must be >= 1 and --max_images >= 0");
  }
  std::vector<std::string> out;
  for (size_t i = 0; i < paths.size(); i += every) {
    if (max_images > 0 && static_cast<int>(out.size()) >= max_images) break;
    out.push_back(paths[i]);
  }
  if (out.empty()) return absl::NotFoundError("no images found");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  Flags flags;
  if (!signmap::ParseFlagMap(argc, argv, &flags) || !flags.count("out")) return Usage();
  const int sources = static_cast<int>(flags.count("images") + flags.count("tum_rgb") + flags.count("sim_world") +
                                       flags.count("from_dbow3"));
  if (sources != 1) {
    std::fprintf(stderr, "give exactly one of --images, --tum_rgb, --sim_world, --from_dbow3\n");
    return Usage();
  }
  const std::string out_path = Get(flags, "out");
  const double wall0 = WallSeconds(), cpu0 = CpuSeconds();

  if (flags.count("from_dbow3")) {
    auto voc = bow::LoadDbow3Vocabulary(Get(flags, "from_dbow3"));
    if (!voc.ok()) return Fail(voc.status());
    if (auto s = bow::SaveVocabulary(*voc, out_path); !s.ok()) return Fail(s);
    std::printf("converted %s: k=%d L=%d %s, %zu words, %zu nodes in %.2f s -> %s (%ju bytes)\n",
                Get(flags, "from_dbow3").c_str(), voc->k(), voc->L(), bow::WeightingName(voc->weighting()),
                voc->num_words(), voc->num_nodes(), WallSeconds() - wall0, out_path.c_str(),
                static_cast<uintmax_t>(fs::file_size(out_path)));
    return 0;
  }

  bow::VocabularyTrainerOptions topt;
  int features = 1000, seed = 1, sim_frames = 200;
  if (!IntFlag(flags, "k", &topt.k) || !IntFlag(flags, "L", &topt.L) || !IntFlag(flags, "seed", &seed) ||
      !IntFlag(flags, "max_iterations", &topt.max_iterations) || !IntFlag(flags, "features", &features) ||
      !IntFlag(flags, "sim_frames", &sim_frames)) {
    return Usage();
  }
  topt.seed = static_cast<uint64_t>(seed);
  const std::map<std::string, bow::WeightingType> weightings = {{"tf-idf", bow::WeightingType::kTfIdf},
                                                                {"tf", bow::WeightingType::kTf},
                                                                {"idf", bow::WeightingType::kIdf},
                                                                {"binary", bow::WeightingType::kBinary}};
  const auto wit = weightings.find(Get(flags, "weighting", "tf-idf"));
  if (wit == weightings.end()) return Fail(absl::InvalidArgumentError("--weighting: tf-idf, tf, idf or binary"));
  topt.weighting = wit->second;
  if (auto s = topt.Validate(); !s.ok()) return Fail(s);

  const std::string orb = Get(flags, "orb", "iorb");
  if (orb != "iorb" && orb != "gorb") return Fail(absl::InvalidArgumentError("--orb: iorb or gorb"));
  signmap::vision::OrbExtractorOptions oopt =
      orb == "iorb" ? signmap::vision::IOrbExtractorOptions() : signmap::vision::GOrbExtractorOptions();
  oopt.num_features = features;
  auto extractor = signmap::vision::CreateOrbExtractor(oopt);
  if (!extractor.ok()) return Fail(extractor.status());

  std::vector<cv::Mat> descriptors;
  size_t total = 0;
  if (flags.count("sim_world")) {
    if (sim_frames < 1) return Fail(absl::InvalidArgumentError("--sim_frames: must be >= 1"));
    const std::vector<std::string> world_names = absl::StrSplit(Get(flags, "sim_world"), ',');
    for (const std::string& name : world_names) {
      auto world = signmap::sim::LoadWorld(name);
      if (!world.ok()) return Fail(world.status());
      auto renderer = signmap::sim::CameraRenderer::Create(*world, signmap::sim::CameraOptions{});
      if (!renderer.ok()) return Fail(renderer.status());
      auto poses = bow::EvenTourPoses(*world, sim_frames);
      if (!poses.ok()) return Fail(poses.status());
      for (const bow::TourPose& p : *poses) {
        auto f = bow::RenderFeatures(**renderer, **extractor, p.T_map_base, descriptors.size());
        if (!f.ok()) return Fail(f.status());
        total += f->descriptors.rows;
        descriptors.push_back(f->descriptors);
      }
    }
  } else {
    auto paths = ImageList(flags);
    if (!paths.ok()) return Fail(paths.status());
    for (const std::string& path : *paths) {
      const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
      if (img.empty()) return Fail(absl::DataLossError(absl::StrCat(path, ": cannot decode image")));
      auto f = (*extractor)->Extract(img);
      if (!f.ok()) return Fail(absl::Status(f.status().code(), absl::StrCat(path, ": ", f.status().message())));
      total += f->descriptors.rows;
      descriptors.push_back(f->descriptors);
    }
  }
  const double wall1 = WallSeconds(), cpu1 = CpuSeconds();
  std::printf("%s features: %zu images, %zu descriptors (%.0f per image) in %.1f s wall, %.1f s CPU\n",
              (*extractor)->Name().c_str(), descriptors.size(), total,
              descriptors.empty() ? 0.0 : static_cast<double>(total) / descriptors.size(), wall1 - wall0,
              cpu1 - cpu0);
  std::fflush(stdout);

  bow::TrainingStats stats;
  auto voc = bow::TrainVocabulary(descriptors, topt, &stats);
  if (!voc.ok()) return Fail(voc.status());
  const double wall2 = WallSeconds(), cpu2 = CpuSeconds();
  if (auto s = bow::SaveVocabulary(*voc, out_path); !s.ok()) return Fail(s);
  std::printf("trained k=%d L=%d %s seed %d: %zu words, %zu nodes (%zu k-medians splits, %.1f iterations each) "
              "in %.1f s wall, %.1f s CPU\n",
              topt.k, topt.L, bow::WeightingName(topt.weighting), seed, voc->num_words(), voc->num_nodes(),
              stats.kmeans_nodes, stats.kmeans_nodes ? static_cast<double>(stats.iterations) / stats.kmeans_nodes : 0.0,
              wall2 - wall1, cpu2 - cpu1);
  std::printf("wrote %s (%ju bytes)\n", out_path.c_str(), static_cast<uintmax_t>(fs::file_size(out_path)));
  return 0;
}
