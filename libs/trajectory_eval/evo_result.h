// Reader for evo's result files (`evo_ape ... --save_results res.zip`), so
// that signmap's numbers can be checked against evo's own.
//
// A result file is a zip archive holding
//  * info.json:  {"title": ..., "ref_name": ..., "est_name": ..., "label": ...}
//  * stats.json: {"rmse": x, "mean": x, "median": x, "std": x, "min": x,
//                 "max": x, "sse": x}
//  * error_array.npz (older evo: a plain .npy of float64 despite the name;
//    newer evo may store more arrays, e.g. timestamps.npy, or a real .npz).
// Only what signmap needs is parsed: flat JSON objects of strings and
// numbers, little-endian float64 1-D .npy arrays, zip entries that are
// stored or deflated.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace signmap::trajectory_eval {

struct EvoResult {
  std::map<std::string, std::string> info;  // info.json
  std::map<std::string, double> stats;      // stats.json
  std::vector<double> error_array;          // per pose / pair error, evo's order
};

// Reads an evo result zip. Errors: NOT_FOUND, or DATA_LOSS for a malformed
// archive, JSON or array (the message names the entry).
absl::StatusOr<EvoResult> ReadEvoResult(const std::string& zip_path);

// The entries of a zip archive's bytes by name (stored or deflated).
absl::StatusOr<std::map<std::string, std::string>> ReadZipEntries(const std::string& bytes);

// A 1-D little-endian float64 .npy array ("<f8", C order) from its bytes.
absl::StatusOr<std::vector<double>> ParseNpyFloat64(const std::string& bytes);

// A flat JSON object whose values are strings or numbers (NaN / Infinity
// as Python's json writes them are accepted); strings are unescaped.
struct FlatJson {
  std::map<std::string, std::string> strings;
  std::map<std::string, double> numbers;
};
absl::StatusOr<FlatJson> ParseFlatJson(const std::string& text);

}  // namespace signmap::trajectory_eval
