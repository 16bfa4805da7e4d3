// Where SimVocabularyPath() (keyframe_bow.h) looks for the committed
// simulator vocabulary when no source folder is given.
#pragma once

#include <string>
#include <vector>

namespace signmap::vslam {

// In order: $SIGNMAP_SOURCE_DIR (when set and not empty), the source tree
// libs/vslam was compiled from (SIGNMAP_VSLAM_SOURCE_DIR, libs/vslam/
// CMakeLists.txt), then the folders one to three levels above the running
// executable (a build folder inside the source tree: build/bin/x,
// build/tests/x); each + "/" + kSimVocabularyRelPath, without duplicates.
std::vector<std::string> SimVocabularyCandidates();

}  // namespace signmap::vslam
