#include "libs/semantic_map/map_types.h"

#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "libs/text/unicode.h"

namespace signmap::semantic_map {
namespace {

bool IsDigit(char32_t c) { return c >= U'0' && c <= U'9'; }
// Letters, approximately: characters that case folding changes or that fold
// to themselves while not being digits, spaces or punctuation.
bool IsLetter(char32_t c) {
  return !IsDigit(c) && !text::IsWhitespace(c) && !text::IsPunctuation(c);
}
bool IsUpper(char32_t c) { return text::FoldCase(c) != c; }

// "512", "512a", "0.20" (punctuation is dropped before this check).
bool IsNumberToken(const std::u32string& token) {
  size_t digits = 0;
  while (digits < token.size() && IsDigit(token[digits])) ++digits;
  return digits > 0 &&
         (digits == token.size() || (digits + 1 == token.size() && IsLetter(token.back())));
}

bool IsRoomWord(const std::u32string& token) {
  std::u32string folded;
  for (const char32_t c : token) folded.push_back(text::FoldCase(c));
  return folded == U"room" || folded == U"rm" || folded == U"no" || folded == U"nr" ||
         folded == U"raum" || folded == U"zimmer";
}

}  // namespace

LandmarkKind ClassifyLandmarkText(absl::string_view utf8) {
  // Tokens split at whitespace, punctuation removed.
  std::vector<std::u32string> tokens(1);
  for (const char32_t c : text::DecodeUtf8(std::string_view(utf8.data(), utf8.size()))) {
    if (text::IsWhitespace(c)) {
      if (!tokens.back().empty()) tokens.emplace_back();
    } else if (!text::IsPunctuation(c)) {
      tokens.back().push_back(c);
    }
  }
  if (tokens.back().empty()) tokens.pop_back();
  if (tokens.empty()) return LandmarkKind::kOther;
  int numbers = 0, room_words = 0, capitalised = 0;
  for (const std::u32string& token : tokens) {
    if (IsNumberToken(token)) {
      ++numbers;
    } else if (IsRoomWord(token)) {
      ++room_words;
    }
    if (IsLetter(token[0]) && IsUpper(token[0])) ++capitalised;
  }
  if (numbers > 0 && numbers + room_words == static_cast<int>(tokens.size())) {
    return LandmarkKind::kRoomNumber;
  }
  if (capitalised > 0) return LandmarkKind::kName;
  return LandmarkKind::kOther;
}

absl::string_view LandmarkKindName(LandmarkKind kind) {
  switch (kind) {
    case LandmarkKind::kRoomNumber:
      return "room_number";
    case LandmarkKind::kName:
      return "name";
    case LandmarkKind::kOther:
      return "other";
    default:
      return "unspecified";
  }
}

namespace {

void PutU32(uint32_t v, std::string* out) {
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void PutU64(uint64_t v, std::string* out) {
  for (int b = 0; b < 8; ++b) out->push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void PutF32(float f, std::string* out) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  PutU32(v, out);
}
uint64_t GetU(const char* p, int bytes) {
  uint64_t v = 0;
  for (int b = 0; b < bytes; ++b) v |= uint64_t{static_cast<uint8_t>(p[b])} << (8 * b);
  return v;
}
float GetF32(const char* p) {
  const uint32_t v = static_cast<uint32_t>(GetU(p, 4));
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}

void PutF64(double d, std::string* out) {
  uint64_t v;
  std::memcpy(&v, &d, 8);
  PutU64(v, out);
}
double GetF64(const char* p) {
  const uint64_t v = GetU(p, 8);
  double d;
  std::memcpy(&d, &v, 8);
  return d;
}

}  // namespace

std::string PackKeyframeCamera(const KeyframeCamera& camera) {
  std::string out;
  if (!camera.known()) return out;
  PutU32(camera.width_px, &out);
  PutU32(camera.height_px, &out);
  for (double v : {camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px}) PutF64(v, &out);
  for (double v : camera.distortion) PutF64(v, &out);
  return out;
}

absl::StatusOr<KeyframeCamera> UnpackKeyframeCamera(absl::string_view packed) {
  KeyframeCamera c;
  if (packed.empty()) return c;
  if (packed.size() != 40 && packed.size() != 80) {
    return absl::InvalidArgumentError(
        absl::StrCat("keyframe camera: ", packed.size(), " bytes; must be 0, 40 or 80"));
  }
  const char* p = packed.data();
  c.width_px = static_cast<uint32_t>(GetU(p, 4));
  c.height_px = static_cast<uint32_t>(GetU(p + 4, 4));
  c.fx_px = GetF64(p + 8);
  c.fy_px = GetF64(p + 16);
  c.cx_px = GetF64(p + 24);
  c.cy_px = GetF64(p + 32);
  for (size_t off = 40; off < packed.size(); off += 8) c.distortion.push_back(GetF64(p + off));
  return c;
}

std::string PackKeyframeFeatures(const std::vector<KeyframeFeature>& features) {
  std::string out;
  out.reserve(features.size() * kKeyframeFeatureBytes);
  for (const KeyframeFeature& f : features) {
    PutF32(f.x_px, &out);
    PutF32(f.y_px, &out);
    PutF32(f.size_px, &out);
    PutF32(f.angle_deg, &out);
    PutU64(static_cast<uint64_t>(f.map_point_id), &out);
    PutU32(static_cast<uint32_t>(f.octave), &out);
    std::string d = f.descriptor.substr(0, kKeyframeDescriptorBytes);
    d.resize(kKeyframeDescriptorBytes, '\0');
    out += d;
  }
  return out;
}

absl::StatusOr<std::vector<KeyframeFeature>> UnpackKeyframeFeatures(absl::string_view packed) {
  if (packed.size() % kKeyframeFeatureBytes != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("keyframe features: ", packed.size(), " bytes is not a multiple of ",
                     kKeyframeFeatureBytes));
  }
  std::vector<KeyframeFeature> out(packed.size() / kKeyframeFeatureBytes);
  for (size_t i = 0; i < out.size(); ++i) {
    const char* p = packed.data() + i * kKeyframeFeatureBytes;
    KeyframeFeature& f = out[i];
    f.x_px = GetF32(p);
    f.y_px = GetF32(p + 4);
    f.size_px = GetF32(p + 8);
    f.angle_deg = GetF32(p + 12);
    f.map_point_id = static_cast<int64_t>(GetU(p + 16, 8));
    f.octave = static_cast<int32_t>(static_cast<uint32_t>(GetU(p + 24, 4)));
    f.descriptor.assign(p + 28, kKeyframeDescriptorBytes);
  }
  return out;
}

}  // namespace signmap::semantic_map
