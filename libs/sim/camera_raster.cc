// Ray casting with a z-buffer. Everything per pixel is a linear function of
// (u, v) — the ray direction, and for a plane n·d, u·d and v·d — so the inner
// loops are a few fused multiply-adds, one division and the bound tests; the
// per-frame coefficients are computed once per surface.
#include "libs/sim/camera_raster.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace signmap::sim {
namespace {

struct Vec3f {
  float x, y, z;
};
inline float Dot(const Vec3f& a, const Vec3f& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3f ToF(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// log2 to ~0.01, enough to pick a mip level.
inline float FastLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const float e = static_cast<float>(static_cast<int>((bits >> 23) & 255) - 128);
  bits = (bits & 0x7FFFFF) | 0x3F800000;
  float m;
  std::memcpy(&m, &bits, sizeof(m));
  return e + (-0.34484843f * m + 2.02466578f) * m - 0.67487759f;
}

inline int FastFloor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

// One mip level prepared for sampling (see MipTexture for the layout).
struct Level {
  const uint8_t* data;
  int w, h, step;  // logical width (without the extra column), rows, bytes per row
  float sx, sy;    // level-0 texel → this level's texel
};

// Bilinear sample at level-0 texel coordinates (tx, ty), texel centres at
// +0.5, in SSE2 (the x86-64 baseline): returns (B, G, R, A) x 16384 as four
// int32. The two horizontal neighbours are one 8-byte load per row; 7-bit
// weights keep every product inside pmaddwd's signed 16-bit range.
inline __m128i Sample(const Level& l, bool wrap, float tx, float ty) {
  const float x = tx * l.sx - 0.5f, y = ty * l.sy - 0.5f;
  int x0 = FastFloor(x), y0 = FastFloor(y);
  int ax = static_cast<int>((x - x0) * 128.0f), ay = static_cast<int>((y - y0) * 128.0f);
  int y1;
  if (wrap) {
    x0 &= l.w - 1, y0 &= l.h - 1, y1 = (y0 + 1) & (l.h - 1);
  } else {
    if (x0 < 0) {
      x0 = 0, ax = 0;
    } else if (x0 >= l.w - 1) {
      x0 = l.w - 1, ax = 0;
    }
    if (y0 < 0) {
      y0 = y1 = 0, ay = 0;
    } else if (y0 >= l.h - 1) {
      y0 = y1 = l.h - 1, ay = 0;
    } else {
      y1 = y0 + 1;
    }
  }
  const __m128i zero = _mm_setzero_si128();
  __m128i top = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(l.data + y0 * l.step + 4 * x0));
  __m128i bot = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(l.data + y1 * l.step + 4 * x0));
  // [b0 g0 r0 a0 b1 g1 r1 a1] → [b0 b1 g0 g1 r0 r1 a0 a1] as 16-bit.
  top = _mm_unpacklo_epi8(_mm_unpacklo_epi8(top, _mm_srli_si128(top, 4)), zero);
  bot = _mm_unpacklo_epi8(_mm_unpacklo_epi8(bot, _mm_srli_si128(bot, 4)), zero);
  const int w00 = (128 - ax) * (128 - ay), w01 = ax * (128 - ay), w10 = (128 - ax) * ay,
            w11 = ax * ay;
  const __m128i wt = _mm_set1_epi32((w01 << 16) | w00), wb = _mm_set1_epi32((w11 << 16) | w10);
  return _mm_add_epi32(_mm_madd_epi16(top, wt), _mm_madd_epi16(bot, wb));
}

// Per-frame linear forms of one surface: q(u, v) = q0 + u qu + v qv.
struct FrameSurface {
  float nd0, ndu, ndv, ud0, udu, udv, vd0, vdu, vdv;
  float num;       // n·(o - c): negative when the camera is in front
  float s_c, w_c;  // (c - o)·u, (c - o)·v
  float u_len, v_len, ppm_u, ppm_v;
  float gain;  // shade x exposure
  int tex;
  int fixed_level;  // >= 0: the plate's level for this frame; -1: per pixel
  bool emissive, text;
};

void ClipNear(std::vector<Eigen::Vector3d>* poly) {
  std::vector<Eigen::Vector3d> out;
  const size_t n = poly->size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = (*poly)[i];
    const Eigen::Vector3d& b = (*poly)[(i + 1) % n];
    const bool ina = a.z() >= kNearPlaneM, inb = b.z() >= kNearPlaneM;
    if (ina) out.push_back(a);
    if (ina != inb) out.push_back(a + (b - a) * ((kNearPlaneM - a.z()) / (b.z() - a.z())));
  }
  poly->swap(out);
}

}  // namespace

double PolygonArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& q = p[i];
    const Eigen::Vector2d& r = p[(i + 1) % p.size()];
    a += q.x() * r.y() - r.x() * q.y();
  }
  return 0.5 * std::abs(a);
}

std::vector<Eigen::Vector2d> ProjectSurface(const Surface& s, const Eigen::Isometry3d& T_camera_map,
                                            const PinholeCanvas& canvas) {
  std::vector<Eigen::Vector3d> poly = {
      T_camera_map * s.origin, T_camera_map * (s.origin + s.u_len_m * s.u),
      T_camera_map * (s.origin + s.u_len_m * s.u + s.v_len_m * s.v),
      T_camera_map * (s.origin + s.v_len_m * s.v)};
  ClipNear(&poly);
  std::vector<Eigen::Vector2d> px;
  for (const Eigen::Vector3d& p : poly) {
    px.emplace_back(canvas.fx * p.x() / p.z() + canvas.cx, canvas.fy * p.y() / p.z() + canvas.cy);
  }
  return px;
}

void RasterizeScene(const Scene& scene, const Eigen::Isometry3d& T_map_camera,
                    const PinholeCanvas& canvas, const ShadingOptions& options, RasterResult* out) {
  const int W = canvas.width, H = canvas.height;
  const Eigen::Matrix3d R = T_map_camera.rotation();
  const Eigen::Vector3d c = T_map_camera.translation();
  const Eigen::Isometry3d T_camera_map = T_map_camera.inverse();
  // d(u, v) = D0 + u Du + v Dv in map.
  const Eigen::Vector3d Du_d = R.col(0) / canvas.fx, Dv_d = R.col(1) / canvas.fy;
  const Eigen::Vector3d D0_d = R.col(2) - canvas.cx * Du_d - canvas.cy * Dv_d;
  const Vec3f D0 = ToF(D0_d), Du = ToF(Du_d), Dv = ToF(Dv_d);
  const float inv_f = static_cast<float>(2.0 / (canvas.fx + canvas.fy));
  const float cam_z = static_cast<float>(c.z());
  const float ceil_z = static_cast<float>(scene.wall_height_m);
  const size_t n_surf = scene.surfaces.size();

  out->bgr.create(H, W, CV_8UC3);
  cv::Mat zbuf(H, W, CV_32F);
  cv::Mat ids(H, W, CV_32S);
  out->text_pixels.assign(n_surf, 0);

  // Floor and ceiling: every ray that is not horizontal hits one of them.
  for (int v = 0; v < H; ++v) {
    float* z = zbuf.ptr<float>(v);
    int* id = ids.ptr<int>(v);
    const float dz_row = D0.z + v * Dv.z;
    for (int u = 0; u < W; ++u) {
      const float dz = dz_row + u * Du.z;
      if (dz < -1e-7f) {
        z[u] = -cam_z / dz, id[u] = 0;
      } else if (dz > 1e-7f) {
        z[u] = (ceil_z - cam_z) / dz, id[u] = 1;
      } else {
        z[u] = std::numeric_limits<float>::infinity(), id[u] = -1;
      }
    }
  }

  // Per-frame surface forms, then the quads into the z-buffer.
  std::vector<FrameSurface> fs(n_surf);
  for (size_t i = 0; i < n_surf; ++i) {
    const Surface& s = scene.surfaces[i];
    FrameSurface& f = fs[i];
    const Vec3f n = ToF(s.normal), uu = ToF(s.u), vv = ToF(s.v);
    f.nd0 = Dot(n, D0), f.ndu = Dot(n, Du), f.ndv = Dot(n, Dv);
    f.ud0 = Dot(uu, D0), f.udu = Dot(uu, Du), f.udv = Dot(uu, Dv);
    f.vd0 = Dot(vv, D0), f.vdu = Dot(vv, Du), f.vdv = Dot(vv, Dv);
    f.num = static_cast<float>(s.normal.dot(s.origin - c));
    f.s_c = static_cast<float>((c - s.origin).dot(s.u));
    f.w_c = static_cast<float>((c - s.origin).dot(s.v));
    f.u_len = static_cast<float>(s.u_len_m), f.v_len = static_cast<float>(s.v_len_m);
    f.ppm_u = static_cast<float>(s.ppm_u), f.ppm_v = static_cast<float>(s.ppm_v);
    f.emissive = s.role == SurfaceRole::kLight;
    f.text = s.role == SurfaceRole::kPlate || s.role == SurfaceRole::kSign;
    f.gain = (f.emissive ? 1.0f : s.shade) * options.exposure;
    f.tex = s.texture;
    f.fixed_level = -1;
    if (i < 2) continue;
    if (!(s.normal.dot(c - s.origin) > 1e-9)) continue;  // back face
    const std::vector<Eigen::Vector2d> poly = ProjectSurface(s, T_camera_map, canvas);
    if (poly.size() < 3) continue;
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (const Eigen::Vector2d& p : poly) {
      u0 = std::min(u0, p.x()), u1 = std::max(u1, p.x()), v0 = std::min(v0, p.y()),
      v1 = std::max(v1, p.y());
    }
    const int iu0 = std::max(0, static_cast<int>(std::floor(u0))),
              iu1 = std::min(W - 1, static_cast<int>(std::ceil(u1)));
    const int iv0 = std::max(0, static_cast<int>(std::floor(v0))),
              iv1 = std::min(H - 1, static_cast<int>(std::ceil(v1)));
    if (iu0 > iu1 || iv0 > iv1) continue;
    if (f.text) {
      // Plates: one level for the whole quad from texture area / screen area.
      const MipTexture& tex = scene.textures[f.tex];
      const double tex_area = static_cast<double>(tex.Width(0)) * tex.Height(0);
      const double level = 0.5 * std::log2(tex_area / std::max(1.0, PolygonArea(poly)));
      f.fixed_level = std::clamp(static_cast<int>(std::floor(level)), 0, tex.NumLevels() - 1);
    }
    const int si = static_cast<int>(i);
    for (int v = iv0; v <= iv1; ++v) {
      float* z = zbuf.ptr<float>(v);
      int* id = ids.ptr<int>(v);
      const float nd_r = f.nd0 + v * f.ndv, ud_r = f.ud0 + v * f.udv, vd_r = f.vd0 + v * f.vdv;
      for (int u = iu0; u <= iu1; ++u) {
        const float nd = nd_r + u * f.ndu;
        if (nd >= -1e-9f) continue;
        const float t = f.num / nd;
        if (t >= z[u] || t < static_cast<float>(kNearPlaneM)) continue;
        const float s_m = f.s_c + t * (ud_r + u * f.udu);
        if (s_m < 0.0f || s_m > f.u_len) continue;
        const float w_m = f.w_c + t * (vd_r + u * f.vdu);
        if (w_m < 0.0f || w_m > f.v_len) continue;
        z[u] = t, id[u] = si;
      }
    }
  }

  // Prepared mip levels per texture.
  std::vector<std::vector<Level>> levels(scene.textures.size());
  for (size_t k = 0; k < scene.textures.size(); ++k) {
    const MipTexture& t = scene.textures[k];
    for (int l = 0; l < t.NumLevels(); ++l) {
      levels[k].push_back({t.levels[l].data, t.Width(l), t.Height(l),
                           static_cast<int>(t.levels[l].step[0]),
                           static_cast<float>(t.Width(l)) / t.Width(0),
                           static_cast<float>(t.Height(l)) / t.Height(0)});
    }
  }

  // Shading.
  const bool want_depth = options.want_depth;
  if (want_depth) out->depth_m.create(H, W, CV_32F);
  const float cam_x = static_cast<float>(c.x()), cam_y = static_cast<float>(c.y());
  const bool lit = options.light_falloff > 0.0f;
  const float falloff = options.light_falloff;
  const bool masked = !options.count_mask.empty();
  const float cxf = static_cast<float>(canvas.cx), inv_fx = static_cast<float>(1.0 / canvas.fx);
  for (int v = 0; v < H; ++v) {
    const float* z = zbuf.ptr<float>(v);
    const int* id = ids.ptr<int>(v);
    uint8_t* px = out->bgr.ptr<uint8_t>(v);
    float* depth = want_depth ? out->depth_m.ptr<float>(v) : nullptr;
    const uint8_t* mask = masked ? options.count_mask.ptr<uint8_t>(v) : nullptr;
    const float yn = static_cast<float>((v - canvas.cy) / canvas.fy);
    const float yn2_1 = 1.0f + yn * yn;
    const float vf = static_cast<float>(v);
    float uf = 0.0f;  // u as float, counted (int → float conversions showed in profiles)
    const Vec3f d_row{D0.x + v * Dv.x, D0.y + v * Dv.y, D0.z + v * Dv.z};
    for (int u = 0; u < W; ++u, px += 3, uf += 1.0f) {
      const int i = id[u];
      if (i < 0) {
        px[0] = px[1] = px[2] = 0;
        if (depth) depth[u] = 0.0f;
        continue;
      }
      if (depth) depth[u] = z[u];
      const float t = z[u];
      const Vec3f d{d_row.x + uf * Du.x, d_row.y + uf * Du.y, d_row.z + uf * Du.z};
      const FrameSurface& f = fs[i];
      float tx, ty, nd;
      if (i < 2) {
        tx = (cam_x + t * d.x) * f.ppm_u;
        ty = (cam_y + t * d.y) * f.ppm_v;
        nd = d.z;
      } else {
        tx = (f.s_c + t * (f.ud0 + uf * f.udu + vf * f.udv)) * f.ppm_u;
        ty = (f.v_len - (f.w_c + t * (f.vd0 + uf * f.vdu + vf * f.vdv))) * f.ppm_v;
        nd = f.nd0 + uf * f.ndu + vf * f.ndv;
      }
      const std::vector<Level>& lv = levels[f.tex];
      int level = f.fixed_level;
      if (level < 0) {
        // Isotropic footprint: ppm t / f, stretched by 1/sqrt(cos) of the incidence.
        const float xn = (uf - cxf) * inv_fx;
        const float a = f.ppm_u * t * inv_f;
        const float d2 = yn2_1 + xn * xn;
        const float q = a * a * a * a * d2 / std::max(nd * nd, 1e-12f);
        level = std::clamp(static_cast<int>(0.25f * FastLog2(q) + 0.5f), 0,
                           static_cast<int>(lv.size()) - 1);
      } else if (f.text && (!masked || mask[u])) {
        ++out->text_pixels[i];
      }
      const __m128i texel = Sample(lv[level], i < 2, tx, ty);
      float g = f.gain;
      if (lit && !f.emissive) {
        const float l = SampleLightMap(scene.light_map, cam_x + t * d.x, cam_y + t * d.y);
        g *= 1.0f - falloff * (1.0f - l);
      }
      const __m128 colour = _mm_mul_ps(_mm_cvtepi32_ps(texel), _mm_set1_ps(g * (1.0f / 16384.0f)));
      const __m128i c16 = _mm_packs_epi32(_mm_cvtps_epi32(colour), _mm_setzero_si128());
      const uint32_t bgra = static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(c16, c16)));
      px[0] = static_cast<uint8_t>(bgra), px[1] = static_cast<uint8_t>(bgra >> 8);
      px[2] = static_cast<uint8_t>(bgra >> 16);
    }
  }
}

}  // namespace signmap::sim
