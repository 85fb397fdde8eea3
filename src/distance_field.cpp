// Exact Euclidean distance transform (Felzenszwalb & Huttenlocher 2012), see distance_field.h.
#include "orchard_plugins/distance_field.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Core>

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

std::size_t DistanceField::memoryBytes() const {
  return data_->capacity() * sizeof(float) + colbuf_.capacity() * sizeof(std::uint16_t) +
         row_.capacity() * sizeof(float) + v_.capacity() * sizeof(int) + z_.capacity() * sizeof(double) +
         cnt_.capacity() * sizeof(std::int32_t) + cols_.capacity() * sizeof(int) + colmask_.capacity();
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

  // Which columns hold an obstacle at all (one vectorised OR over the bytes): every other
  // column is infinitely far in every row and takes no part in pass 2.
  colmask_.assign(static_cast<std::size_t>(w), 0);
  {
    std::uint8_t* __restrict__ m = colmask_.data();
    for (int y = 0; y < hgt; ++y) {
      const std::uint8_t* __restrict__ cr = c + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) m[x] |= static_cast<std::uint8_t>((cr[x] >= thr) & (cr[x] != cost::kUnknown));
    }
  }
  cols_.clear();
  for (int x = 0; x < w; ++x)
    if (colmask_[x]) cols_.push_back(x);
  has_obstacles_ = !cols_.empty();
  if (!has_obstacles_) {
    std::fill(out, out + n, kInf);
    return;
  }

  // Pass 1: distance (in cells) along each obstacle column to the nearest obstacle of that
  // column, a forward and a backward sweep with one integer counter per column, written into
  // the output rows (pass 2 reads them back row by row). Branch-free; when most columns hold an
  // obstacle the sweeps run over whole rows (vectorised), else over the obstacle columns only.
  constexpr std::int32_t kFar = 1 << 28;
  // Dense when most columns hold an obstacle, or the map is too tall for 16-bit counters.
  const bool dense = cols_.size() * 2 > static_cast<std::size_t>(w) || hgt >= 65535;
  const int nc = dense ? w : static_cast<int>(cols_.size());
  cnt_.assign(static_cast<std::size_t>(nc), kFar);
  std::int32_t* __restrict__ cnt = cnt_.data();
  const int* __restrict__ cols = cols_.data();
  if (dense) {
    for (int y = 0; y < hgt; ++y) {
      const std::uint8_t* __restrict__ cr = c + static_cast<std::size_t>(y) * w;
      float* __restrict__ o = out + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const std::int32_t cv = cr[x];
        const std::int32_t keep = (cv < thr) | (cv == cost::kUnknown);  // 1: not an obstacle
        const std::int32_t v = (cnt[x] + 1) * keep;
        cnt[x] = v;
        o[x] = static_cast<float>(v);
      }
    }
    std::fill(cnt_.begin(), cnt_.end(), kFar);
    for (int y = hgt - 1; y >= 0; --y) {
      const std::uint8_t* __restrict__ cr = c + static_cast<std::size_t>(y) * w;
      float* __restrict__ o = out + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const std::int32_t cv = cr[x];
        const std::int32_t keep = (cv < thr) | (cv == cost::kUnknown);
        const std::int32_t v = (cnt[x] + 1) * keep;
        cnt[x] = v;
        o[x] = std::min(o[x], static_cast<float>(v));
      }
    }
  } else {
    // Compact column distances: (rows, obstacle columns) uint16, saturating at kFar16; small
    // (a fraction of a byte per cell) and cache resident, so the output is written only once.
    constexpr std::int32_t kFar16 = 65535;
    colbuf_.resize(static_cast<std::size_t>(hgt) * static_cast<std::size_t>(nc));
    std::uint16_t* __restrict__ cb = colbuf_.data();
    std::fill(cnt_.begin(), cnt_.end(), kFar16);
    for (int y = 0; y < hgt; ++y) {
      const std::uint8_t* __restrict__ cr = c + static_cast<std::size_t>(y) * w;
      std::uint16_t* __restrict__ row = cb + static_cast<std::size_t>(y) * nc;
      for (int j = 0; j < nc; ++j) {
        const std::int32_t cv = cr[cols[j]];
        const std::int32_t keep = (cv < thr) | (cv == cost::kUnknown);
        const std::int32_t v = std::min(cnt[j] + 1, kFar16) * keep;
        cnt[j] = v;
        row[j] = static_cast<std::uint16_t>(v);
      }
    }
    std::fill(cnt_.begin(), cnt_.end(), kFar16);
    for (int y = hgt - 1; y >= 0; --y) {
      const std::uint8_t* __restrict__ cr = c + static_cast<std::size_t>(y) * w;
      std::uint16_t* __restrict__ row = cb + static_cast<std::size_t>(y) * nc;
      for (int j = 0; j < nc; ++j) {
        const std::int32_t cv = cr[cols[j]];
        const std::int32_t keep = (cv < thr) | (cv == cost::kUnknown);
        const std::int32_t v = std::min(cnt[j] + 1, kFar16) * keep;
        cnt[j] = v;
        row[j] = static_cast<std::uint16_t>(std::min<std::int32_t>(row[j], v));
      }
    }
  }

  // Pass 2: along each row, the lower envelope of the parabolas (q - x)^2 + g(x)^2 over the
  // columns x that hold an obstacle (every other column is infinitely far in every row)
  // (F&H 2012, algorithm DT(f)); then metres.
  row_.resize(static_cast<std::size_t>(w));
  v_.resize(static_cast<std::size_t>(w));
  z_.resize(static_cast<std::size_t>(w) + 1);
  const float resf = static_cast<float>(grid.resolution);
  const int nc_cols = static_cast<int>(cols_.size());
  if (dense) colbuf_.clear();
  for (int y = 0; y < hgt; ++y) {
    float* o = out + static_cast<std::size_t>(y) * w;
    float* f = row_.data();
    int* v = v_.data();
    double* z = z_.data();
    const std::uint16_t* cbr = dense ? nullptr : colbuf_.data() + static_cast<std::size_t>(y) * nc;
    int k = -1;
    for (int jc = 0; jc < nc_cols; ++jc) {
      const int q = cols[jc];
      const float g = dense ? o[q] : static_cast<float>(cbr[jc]);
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
    // Parabola j is the lowest for the integer q in (z[j], z[j + 1]]: squared distances in a
    // plain loop per run, then one vectorised sqrt * resolution over the whole row.
    for (int j = 0; j <= k; ++j) {
      const int qs = (j == 0 || z[j] < 0.0) ? 0 : static_cast<int>(std::floor(z[j])) + 1;
      const double ze = z[j + 1];
      const int qe = ze >= w - 1 ? w - 1 : static_cast<int>(std::floor(ze));
      const float fv = f[v[j]];
      const int vj = v[j];
      for (int q = qs; q <= qe; ++q) {
        const float dx = static_cast<float>(q - vj);
        o[q] = dx * dx + fv;
      }
    }
    Eigen::Map<Eigen::ArrayXf> row(o, w);
    row = row.sqrt() * resf;
  }
}

}  // namespace orchard_plugins
