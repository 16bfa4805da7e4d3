// SimVocabularyPath() (keyframe_bow.h, vocabulary_lookup.h) finds the
// committed vocabulary libs/vslam/data/sim_orb_k8_l4.bowv without
// SIGNMAP_SOURCE_DIR (compiled-in source tree, executable-relative folders),
// keeps the environment variable as the first choice, and the file it finds
// loads as the k = 8, L = 4 vocabulary.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "gtest/gtest.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/vocabulary_lookup.h"

namespace signmap::vslam {
namespace {

namespace fs = std::filesystem;

// Sets (or unsets, with nullopt) SIGNMAP_SOURCE_DIR for one test.
class ScopedSourceDirEnv {
 public:
  explicit ScopedSourceDirEnv(const std::optional<std::string>& value) {
    if (const char* old = std::getenv("SIGNMAP_SOURCE_DIR")) old_ = old;
    if (value) {
      setenv("SIGNMAP_SOURCE_DIR", value->c_str(), 1);
    } else {
      unsetenv("SIGNMAP_SOURCE_DIR");
    }
  }
  ~ScopedSourceDirEnv() {
    if (old_) {
      setenv("SIGNMAP_SOURCE_DIR", old_->c_str(), 1);
    } else {
      unsetenv("SIGNMAP_SOURCE_DIR");
    }
  }

 private:
  std::optional<std::string> old_;
};

const fs::path kCommitted = fs::path(SIGNMAP_SOURCE_DIR) / kSimVocabularyRelPath;

TEST(VocabularyLookupTest, FindsCommittedFileWithoutEnvironment) {
  ASSERT_TRUE(fs::is_regular_file(kCommitted)) << kCommitted;
  ScopedSourceDirEnv env(std::nullopt);
  absl::StatusOr<std::string> path = SimVocabularyPath();
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_TRUE(fs::equivalent(*path, kCommitted)) << *path;
  absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> voc = LoadVocabularyFile(*path);
  ASSERT_TRUE(voc.ok()) << voc.status();
  EXPECT_EQ((*voc)->k(), 8);
  EXPECT_EQ((*voc)->L(), 4);
}

TEST(VocabularyLookupTest, EmptyEnvironmentIsIgnored) {
  ScopedSourceDirEnv env{std::string()};
  absl::StatusOr<std::string> path = SimVocabularyPath();
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_TRUE(fs::equivalent(*path, kCommitted)) << *path;
}

TEST(VocabularyLookupTest, EnvironmentComesFirst) {
  // A copy of the source layout elsewhere: the environment variable wins.
  const fs::path root = fs::temp_directory_path() / "signmap_vocabulary_lookup_test";
  fs::remove_all(root);
  fs::create_directories((root / kSimVocabularyRelPath).parent_path());
  fs::copy_file(kCommitted, root / kSimVocabularyRelPath);
  {
    ScopedSourceDirEnv env(root.string());
    const std::vector<std::string> c = SimVocabularyCandidates();
    ASSERT_GE(c.size(), 2u);
    EXPECT_EQ(c[0], (root / kSimVocabularyRelPath).string());
    absl::StatusOr<std::string> path = SimVocabularyPath();
    ASSERT_TRUE(path.ok()) << path.status();
    EXPECT_EQ(*path, (root / kSimVocabularyRelPath).string());
  }
  fs::remove_all(root);
}

TEST(VocabularyLookupTest, MissingEnvironmentFolderFallsBack) {
  ScopedSourceDirEnv env(std::string("/nonexistent/signmap"));
  const std::vector<std::string> c = SimVocabularyCandidates();
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c[0], std::string("/nonexistent/signmap/") + kSimVocabularyRelPath);
  absl::StatusOr<std::string> path = SimVocabularyPath();
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_TRUE(fs::equivalent(*path, kCommitted)) << *path;
}

TEST(VocabularyLookupTest, CandidatesAreCompiledTreeThenExecutableFolders) {
  ScopedSourceDirEnv env(std::nullopt);
  const std::vector<std::string> c = SimVocabularyCandidates();
  ASSERT_FALSE(c.empty());
  // The compiled-in tree is this test's source tree (both PROJECT_SOURCE_DIR).
  EXPECT_EQ(c[0], kCommitted.string());
  // This binary lives in <build>/tests: two levels up (the folder holding the
  // build folder) is a candidate (merged with c[0] when it is the same tree).
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const std::string up2 =
      (exe.parent_path().parent_path().parent_path() / kSimVocabularyRelPath).string();
  EXPECT_NE(std::find(c.begin(), c.end(), up2), c.end()) << up2;
  EXPECT_LE(c.size(), 4u);  // compiled tree + at most three executable folders
}

TEST(VocabularyLookupTest, ExplicitSourceDirIsUsedAsGiven) {
  absl::StatusOr<std::string> path = SimVocabularyPath("/some/tree");
  ASSERT_TRUE(path.ok());
  EXPECT_EQ(*path, std::string("/some/tree/") + kSimVocabularyRelPath);
}

}  // namespace
}  // namespace signmap::vslam
