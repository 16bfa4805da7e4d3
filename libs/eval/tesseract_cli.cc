#include "libs/eval/tesseract_cli.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/strings/ascii.h"

namespace signmap::eval {
namespace {

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out.push_back(c);
    }
  }
  return out + "'";
}

absl::StatusOr<std::string> RunCommand(const std::string& command) {
  FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) return absl::InternalError(absl::StrCat("popen failed: ", command));
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  const int rc = ::pclose(p);
  if (rc != 0) {
    return absl::InternalError(absl::StrCat("exit status ", rc, " from: ", command));
  }
  return out;
}

// Parses TSV output of `pages` images (page_num 1..pages).
bool ParseTsv(const std::string& out, size_t pages, std::vector<std::string>* texts,
              std::vector<std::vector<CliLine>>* lines) {
  struct Key {
    int block, par, line;
    bool operator<(const Key& o) const {
      return std::tie(block, par, line) < std::tie(o.block, o.par, o.line);
    }
  };
  std::vector<std::map<Key, CliLine>> per_page(pages);
  std::vector<std::map<Key, std::vector<double>>> confs(pages);
  size_t seen_pages = 0;
  for (absl::string_view row : absl::StrSplit(out, '\n')) {
    std::vector<std::string> f = absl::StrSplit(row, '\t');
    if (f.size() < 11 || f[0] == "level") continue;
    int level = 0, page = 0, block = 0, par = 0, line = 0, left = 0, top = 0, w = 0, h = 0;
    double conf = -1;
    if (!absl::SimpleAtoi(f[0], &level) || !absl::SimpleAtoi(f[1], &page) ||
        !absl::SimpleAtoi(f[2], &block) || !absl::SimpleAtoi(f[3], &par) ||
        !absl::SimpleAtoi(f[4], &line) || !absl::SimpleAtoi(f[6], &left) ||
        !absl::SimpleAtoi(f[7], &top) || !absl::SimpleAtoi(f[8], &w) ||
        !absl::SimpleAtoi(f[9], &h) || !absl::SimpleAtod(f[10], &conf)) {
      continue;
    }
    if (page < 1 || static_cast<size_t>(page) > pages) return false;
    seen_pages = std::max(seen_pages, static_cast<size_t>(page));
    const Key key{block, par, line};
    if (level == 4) {
      per_page[page - 1][key].box = cv::Rect(left, top, w, h);
    } else if (level == 5 && conf >= 0 && f.size() >= 12) {
      std::string word(absl::StripAsciiWhitespace(f[11]));
      if (word.empty()) continue;
      CliLine& l = per_page[page - 1][key];
      if (!l.text.empty()) l.text += " ";
      l.text += word;
      confs[page - 1][key].push_back(conf);
    }
  }
  if (seen_pages != pages) return false;
  for (size_t p = 0; p < pages; ++p) {
    std::vector<CliLine> page_lines;
    std::string text;
    for (auto& [key, l] : per_page[p]) {
      if (l.text.empty()) continue;
      const std::vector<double>& c = confs[p][key];
      double sum = 0;
      for (double v : c) sum += v;
      l.confidence = c.empty() ? 0 : sum / c.size();
      text += l.text + "\n";
      page_lines.push_back(l);
    }
    texts->push_back(text);
    lines->push_back(std::move(page_lines));
  }
  return true;
}

}  // namespace

bool TesseractCliAvailable(const std::string& executable) {
  const std::string cmd = absl::StrCat(ShellQuote(executable), " --version >/dev/null 2>&1");
  return std::system(cmd.c_str()) == 0;
}

absl::StatusOr<TesseractCliResult> RunTesseractCliOnFiles(const std::vector<std::string>& paths,
                                                          const std::string& scratch_dir,
                                                          const TesseractCliOptions& options) {
  if (!TesseractCliAvailable(options.executable)) {
    return absl::FailedPreconditionError(
        absl::StrCat("the '", options.executable, "' command is not installed (apt install tesseract-ocr)"));
  }
  std::error_code ec;
  std::filesystem::create_directories(scratch_dir, ec);
  TesseractCliResult result;
  const int batch = std::max(1, options.batch_size);
  for (size_t start = 0; start < paths.size(); start += batch) {
    const size_t end = std::min(paths.size(), start + batch);
    const std::string list = (std::filesystem::path(scratch_dir) /
                              absl::StrFormat("tesseract_list_%06d.txt", start))
                                 .string();
    {
      std::ofstream f(list);
      for (size_t i = start; i < end; ++i) f << paths[i] << "\n";
      if (!f) return absl::InternalError(absl::StrCat("cannot write ", list));
    }
    const std::string cmd = absl::StrCat("OMP_THREAD_LIMIT=1 ", ShellQuote(options.executable), " ",
                                         ShellQuote(list), " - --psm ", options.psm, " -l ",
                                         ShellQuote(options.language), " ", options.extra_args,
                                         options.tsv ? " tsv" : "", " 2>/dev/null");
    const auto t0 = std::chrono::steady_clock::now();
    absl::StatusOr<std::string> out = RunCommand(cmd);
    result.total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!out.ok()) return out.status();
    if (options.tsv) {
      if (!ParseTsv(*out, end - start, &result.texts, &result.lines)) {
        return absl::InternalError(absl::StrCat("tesseract TSV output does not hold ", end - start,
                                                " pages (", list, ")"));
      }
      continue;
    }
    std::vector<std::string> pages = absl::StrSplit(*out, '\f');
    // A trailing separator (some versions) leaves an empty last piece.
    if (pages.size() == end - start + 1 && pages.back().find_first_not_of(" \n") == std::string::npos) {
      pages.pop_back();
    }
    if (pages.size() != end - start) {
      return absl::InternalError(absl::StrCat("tesseract printed ", pages.size(), " pages for ",
                                              end - start, " images (", list, ")"));
    }
    for (std::string& p : pages) result.texts.push_back(std::move(p));
  }
  return result;
}

absl::StatusOr<TesseractCliResult> RunTesseractCli(const std::vector<cv::Mat>& images,
                                                   const std::string& scratch_dir,
                                                   const TesseractCliOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(scratch_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", scratch_dir, ": ", ec.message()));
  std::vector<std::string> paths;
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string path =
        (std::filesystem::path(scratch_dir) / absl::StrFormat("img_%06d.png", i)).string();
    if (images[i].empty() || !cv::imwrite(path, images[i])) {
      return absl::InternalError(absl::StrCat("cannot write ", path));
    }
    paths.push_back(path);
  }
  return RunTesseractCliOnFiles(paths, scratch_dir, options);
}

}  // namespace signmap::eval
