// `signmap eval …`: the evaluations that reproduce the papers' tables
// (DESIGN.md "Evaluation"; libs/eval).
//
//   signmap eval ocr --out DIR [--frames N] [--seed S] [--limit_iiit5k N] ...
//       the OCR tables of papers 000, 001 and 003 in one run -> DIR/report.md
//   signmap eval textdet-list --out DIR [--frames N] [--seed S]
//       simulator door-area frames in signmap-train-textdet's list format
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace signmap::cli {

// Runs `signmap eval <args…>` (args start after "eval"). Writes results to
// `out` and progress/messages to `err`; returns kExitOk, kExitError or
// kExitUsage. `eval ocr` re-executes the process (/proc/self/exe) once with
// OMP_THREAD_LIMIT=1 when that variable is unset, because libgomp reads it
// only at start-up and Tesseract is ~10x slower without it.
int RunEval(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// The usage text of `signmap eval`.
std::string EvalUsage();

}  // namespace signmap::cli
