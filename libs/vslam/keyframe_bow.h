// Bag-of-words glue between libs/bow and the visual SLAM: loading the
// vocabulary, BoW vectors and direct indices of frames/keyframes.
//
// The project's vocabulary for the simulator worlds is committed as
// libs/vslam/data/sim_orb_k8_l4.bowv (how it was trained: data/README.md).
#pragma once

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/bow/vocabulary.h"
#include "libs/vslam/frame.h"

namespace signmap::vslam {

// Relative path of the simulator vocabulary inside the source tree.
inline constexpr char kSimVocabularyRelPath[] = "libs/vslam/data/sim_orb_k8_l4.bowv";

// `source_dir` + "/" + kSimVocabularyRelPath; with an empty source_dir the first
// existing SimVocabularyCandidates() file (vocabulary_lookup.h), else NOT_FOUND.
absl::StatusOr<std::string> SimVocabularyPath(const std::string& source_dir = "");

// Loads a vocabulary: the project's binary format (.bowv) or a DBoW3 file
// (.yml, .yml.gz, .xml, .xml.gz), chosen by the file name.
absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> LoadVocabularyFile(const std::string& path);

// The direct-index level used for guided matching: `levels_up` above the
// leaves (ORB-SLAM uses 2 of 6), at least 1.
int DirectIndexLevel(const bow::Vocabulary& vocabulary, int levels_up);

// Fills frame->bow and frame->bow_features from frame->descriptors. A frame
// without descriptors gets empty vectors (OK).
absl::Status ComputeFrameBow(const bow::Vocabulary& vocabulary, int direct_index_level,
                             Frame* frame);

}  // namespace signmap::vslam
