// Exact Euclidean distance transform (Felzenszwalb & Huttenlocher 2012), see distance_field.h.
#include "orchard_plugins/distance_field.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

namespace orchard_plugins {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
inline std::uint64_t rotl(std::uint64_t v, int r) { return (v << r) | (v >> (64 - r)); }
}  // namespace

DistanceField::DistanceField() : data_(std::make_shared<std::vector<float>>()) {}

std::uint64_t DistanceField::hashBytes(const std::uint8_t* data, std::size_t n) {
  // Four independent multiply-rotate lanes over 8-byte words (instruction-level parallelism),
  // then a tail and a final avalanche. Not cryptographic: a change detector.
  constexpr std::uint64_t kP1 = 0x9E3779B185EBCA87ULL;
  constexpr std::uint64_t kP2 = 0xC2B2AE3D27D4EB4FULL;
  std::uint64_t h[4] = {kP1, kP2, kP1 ^ kP2, kP1 * 3};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    for (int l = 0; l < 4; ++l) {
      std::uint64_t w;
      std::memcpy(&w, data + i + 8 * l, 8);
      h[l] = rotl(h[l] + w * kP2, 31) * kP1;
    }
  }
  std::uint64_t acc = rotl(h[0], 1) + rotl(h[1], 7) + rotl(h[2], 12) + rotl(h[3], 18);
  for (; i < n; ++i) acc = (acc ^ data[i]) * kP1;
  acc ^= static_cast<std::uint64_t>(n);
  acc ^= acc >> 33;
  acc *= kP2;
  acc ^= acc >> 29;
  return acc;
}

float DistanceField::distanceAt(double wx, double wy) const {
  if (width_ <= 0 || !std::isfinite(wx) || !std::isfinite(wy)) return 0.0f;
  const double fx = std::floor((wx - origin_x_) / resolution_);
  const double fy = std::floor((wy - origin_y_) / resolution_);
  if (fx < 0.0 || fy < 0.0 || fx >= width_ || fy >= height_) return 0.0f;
  return distance(static_cast<int>(fx), static_cast<int>(fy));
}

bool DistanceField::update(const GridView& grid, std::uint8_t obstacle_threshold) {
  const auto t0 = Clock::now();
  if (!grid.valid()) {
    if (data_.use_count() > 1) data_ = std::make_shared<std::vector<float>>();
    data_->clear();
    width_ = height_ = 0;
    have_key_ = false;
    has_obstacles_ = false;
    last_compute_ms_ = 0.0;
    last_update_ms_ = msSince(t0);
    return true;
  }
  const std::uint64_t h = hashBytes(grid.data, grid.size());
  if (have_key_ && h == hash_ && grid.width == width_ && grid.height == height_ &&
      grid.resolution == resolution_ && grid.origin_x == origin_x_ && grid.origin_y == origin_y_ &&
      obstacle_threshold == threshold_) {
    last_compute_ms_ = 0.0;
    last_update_ms_ = msSince(t0);
    return false;
  }
  const auto t1 = Clock::now();
  threshold_ = obstacle_threshold;
  compute(grid);
  hash_ = h;
  have_key_ = true;
  ++compute_count_;
  last_compute_ms_ = msSince(t1);
  last_update_ms_ = msSince(t0);
  return true;
}

void DistanceField::compute(const GridView& grid) {
  const int w = grid.width;
  const int hgt = grid.height;
  const std::size_t n = grid.size();
  if (grid.width != width_ || grid.height != height_ || data_->size() != n) {
    // A new buffer, so numpy views of the old one (held through shared()) stay valid.
    data_ = std::make_shared<std::vector<float>>(n);
  }
  width_ = w;
  height_ = hgt;
  resolution_ = grid.resolution;
  origin_x_ = grid.origin_x;
  origin_y_ = grid.origin_y;
  float* out = data_->data();
  const std::uint8_t* c = grid.data;
  const std::uint8_t thr = threshold_;
  constexpr float kInf = std::numeric_limits<float>::infinity();

  // Pass 1: distance (in cells) along each column to the nearest obstacle of that column, as a
  // forward and a backward sweep over whole rows.
  bool any = false;
  for (int x = 0; x < w; ++x) {
    const bool obs = c[x] >= thr && c[x] != cost::kUnknown;
    out[x] = obs ? 0.0f : kInf;
    any = any || obs;
  }
  for (int y = 1; y < hgt; ++y) {
    const std::uint8_t* cr = c + static_cast<std::size_t>(y) * w;
    float* o = out + static_cast<std::size_t>(y) * w;
    const float* prev = o - w;
    bool row_any = false;
    for (int x = 0; x < w; ++x) {
      const bool obs = cr[x] >= thr && cr[x] != cost::kUnknown;
      row_any |= obs;
      o[x] = obs ? 0.0f : prev[x] + 1.0f;
    }
    any = any || row_any;
  }
  has_obstacles_ = any;
  if (!any) {
    std::fill(out, out + n, kInf);
    return;
  }
  for (int y = hgt - 2; y >= 0; --y) {
    float* o = out + static_cast<std::size_t>(y) * w;
    const float* next = o + w;
    for (int x = 0; x < w; ++x) {
      const float cand = next[x] + 1.0f;
      if (cand < o[x]) o[x] = cand;
    }
  }

  // Pass 2: along each row, the lower envelope of the parabolas (q - x)^2 + g(x)^2 over the
  // columns x with a finite column distance g (F&H 2012, algorithm DT(f)); then metres.
  row_.resize(static_cast<std::size_t>(w));
  v_.resize(static_cast<std::size_t>(w));
  z_.resize(static_cast<std::size_t>(w) + 1);
  const double res = grid.resolution;
  for (int y = 0; y < hgt; ++y) {
    float* o = out + static_cast<std::size_t>(y) * w;
    float* f = row_.data();
    int* v = v_.data();
    double* z = z_.data();
    int k = -1;
    for (int q = 0; q < w; ++q) {
      const float g = o[q];
      if (g == kInf) {
        f[q] = kInf;
        continue;
      }
      f[q] = g * g;  // exact: g <= 2^12 for any sane map, g^2 well below 2^24
      if (k < 0) {
        k = 0;
        v[0] = q;
        z[0] = -std::numeric_limits<double>::infinity();
        z[1] = std::numeric_limits<double>::infinity();
        continue;
      }
      const double fq = static_cast<double>(f[q]) + static_cast<double>(q) * q;
      // z[0] = -inf, so k never drops below 0.
      double s = 0.0;
      for (;;) {
        const int p = v[k];
        s = (fq - (static_cast<double>(f[p]) + static_cast<double>(p) * p)) / (2.0 * (q - p));
        if (s > z[k]) break;
        --k;
      }
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
    }
    if (k < 0) continue;  // no finite column distance in this row: impossible when any obstacle
    int j = 0;
    for (int q = 0; q < w; ++q) {
      while (z[j + 1] < q) ++j;
      const double dx = static_cast<double>(q - v[j]);
      o[q] = static_cast<float>(std::sqrt(dx * dx + static_cast<double>(f[v[j]])) * res);
    }
  }
}

}  // namespace orchard_plugins
