// RPLIDAR legacy express capsules: see rplidar_express.h for the byte layout and the formula.
#include "orchard_plugins/devices/rplidar_express.h"

#include <algorithm>

#include "orchard_plugins/devices/rplidar_protocol.h"

namespace orchard_plugins {
namespace rplidar {

namespace {
constexpr long kFullTurnQ6 = 360L * 64L;                                   ///< [deg/64]
constexpr long kFullTurnRaw = kFullTurnQ6 * static_cast<long>(kSamplesPerCapsule);  ///< [deg/64/32]

std::uint16_t le16(const std::uint8_t* b) {
  return static_cast<std::uint16_t>(b[0] | (static_cast<std::uint16_t>(b[1]) << 8));
}
void putLe16(std::uint8_t* b, std::uint16_t v) {
  b[0] = static_cast<std::uint8_t>(v & 0xFF);
  b[1] = static_cast<std::uint8_t>(v >> 8);
}
/// 6-bit two's complement -> -32..31.
std::int8_t signExtend6(unsigned v) {
  v &= 0x3F;
  return static_cast<std::int8_t>((v & 0x20) ? static_cast<int>(v) - 64 : static_cast<int>(v));
}
long floorMod(long a, long m) {
  const long r = a % m;
  return r < 0 ? r + m : r;
}
}  // namespace

std::uint8_t capsuleChecksum(const std::uint8_t* b) {
  std::uint8_t x = 0;
  for (std::size_t i = 2; i < kCapsuleSize; ++i) x ^= b[i];
  return x;
}

bool capsuleLooksValid(const std::uint8_t* b) {
  if ((b[0] >> 4) != kCapsuleSync1 || (b[1] >> 4) != kCapsuleSync2) return false;
  const std::uint8_t checksum = static_cast<std::uint8_t>((b[0] & 0x0F) | ((b[1] & 0x0F) << 4));
  if (checksum != capsuleChecksum(b)) return false;
  return (le16(b + 2) & 0x7FFF) < kFullTurnQ6;
}

ExpressCapsule decodeCapsule(const std::uint8_t* b) {
  ExpressCapsule c;
  const std::uint16_t w = le16(b + 2);
  c.start_angle_q6 = w & 0x7FFF;
  c.start = (w & 0x8000) != 0;
  for (std::size_t j = 0; j < kCabinsPerCapsule; ++j) {
    const std::uint8_t* cabin = b + 4 + 5 * j;
    const std::uint16_t d1 = le16(cabin);
    const std::uint16_t d2 = le16(cabin + 2);
    const std::uint8_t offsets = cabin[4];
    c.distance_mm[2 * j] = d1 >> 2;
    c.distance_mm[2 * j + 1] = d2 >> 2;
    c.dtheta_q3[2 * j] = signExtend6(((d1 & 0x3u) << 4) | (offsets & 0x0Fu));
    c.dtheta_q3[2 * j + 1] = signExtend6(((d2 & 0x3u) << 4) | (offsets >> 4));
  }
  return c;
}

void encodeCapsule(const ExpressCapsule& c, std::vector<std::uint8_t>& out) {
  std::uint8_t b[kCapsuleSize] = {0};
  putLe16(b + 2, static_cast<std::uint16_t>((c.start_angle_q6 & 0x7FFF) | (c.start ? 0x8000 : 0)));
  for (std::size_t j = 0; j < kCabinsPerCapsule; ++j) {
    std::uint8_t* cabin = b + 4 + 5 * j;
    unsigned t[2];
    std::uint16_t d[2];
    for (int s = 0; s < 2; ++s) {
      const std::size_t k = 2 * j + static_cast<std::size_t>(s);
      d[s] = std::min<std::uint16_t>(c.distance_mm[k], kCapsuleMaxDistanceMm);
      const int dt = std::max(kDthetaMinQ3, std::min(kDthetaMaxQ3, static_cast<int>(c.dtheta_q3[k])));
      t[s] = static_cast<unsigned>(dt) & 0x3Fu;  // two's complement, 6 bits
    }
    putLe16(cabin, static_cast<std::uint16_t>((d[0] << 2) | (t[0] >> 4)));
    putLe16(cabin + 2, static_cast<std::uint16_t>((d[1] << 2) | (t[1] >> 4)));
    cabin[4] = static_cast<std::uint8_t>((t[0] & 0x0F) | ((t[1] & 0x0F) << 4));
  }
  const std::uint8_t checksum = capsuleChecksum(b);
  b[0] = static_cast<std::uint8_t>((kCapsuleSync1 << 4) | (checksum & 0x0F));
  b[1] = static_cast<std::uint8_t>((kCapsuleSync2 << 4) | (checksum >> 4));
  out.insert(out.end(), b, b + kCapsuleSize);
}

int angleDiffQ6(std::uint16_t a_q6, std::uint16_t b_q6) {
  const int a = a_q6, b = b_q6;
  return a <= b ? b - a : static_cast<int>(kFullTurnQ6) + b - a;
}

// ---------------------------------------------------------------------------------------------
// CapsuleSequencer

void CapsuleSequencer::expand(const ExpressCapsule& c, int span_q6, std::vector<ScanSample>& out) {
  // Work in deg/64/32 so that omega + span * k / 32 is exact: raw_k = 32 omega + span k.
  const long base = static_cast<long>(c.start_angle_q6) * static_cast<long>(kSamplesPerCapsule);
  for (std::size_t k = 0; k < kSamplesPerCapsule; ++k) {
    const long raw = floorMod(base + static_cast<long>(span_q6) * static_cast<long>(k), kFullTurnRaw);
    // dtheta [deg/8] -> [deg/64/32]: * 8 * 32.
    const long compensated = raw - static_cast<long>(c.dtheta_q3[k]) * 8L * static_cast<long>(kSamplesPerCapsule);
    const long half = static_cast<long>(kSamplesPerCapsule) / 2;
    long q6 = floorMod(compensated + half, kFullTurnRaw) / static_cast<long>(kSamplesPerCapsule);
    if (q6 >= kFullTurnQ6) q6 -= kFullTurnQ6;
    ScanSample s;
    s.angle_q6 = static_cast<std::uint16_t>(q6);
    s.distance_q2 = static_cast<std::uint16_t>(c.distance_mm[k] << 2);
    s.quality = c.distance_mm[k] != 0 ? kExpressQuality : 0;
    s.start = (last_raw_ >= 0 && raw < last_raw_) ? 1 : 0;  // raw angle wrapped: a new scan
    last_raw_ = raw;
    out.push_back(s);
  }
  ++stats_.capsules_expanded;
}

void CapsuleSequencer::push(const ExpressCapsule& c, int gap, std::vector<ScanSample>& out) {
  ++stats_.capsules_in;
  if (c.start) {
    // A new express scan: the held capsule (if any) cannot be interpolated across it.
    if (has_held_) ++stats_.capsules_dropped;
    has_held_ = false;
    last_span_q6_ = -1;
  } else if (has_held_ && gap < 0) {
    breakSequence(out);
  } else if (has_held_) {
    const int span = angleDiffQ6(held_.start_angle_q6, c.start_angle_q6) / (gap + 1);
    expand(held_, span, out);
    last_span_q6_ = span;
  }
  held_ = c;
  has_held_ = true;
  held_confirmed_ = gap >= 0;
}

void CapsuleSequencer::breakSequence(std::vector<ScanSample>& out) {
  if (!has_held_) return;
  if (held_confirmed_ && last_span_q6_ >= 0) {
    expand(held_, last_span_q6_, out);
    ++stats_.capsules_estimated;
  } else {
    ++stats_.capsules_dropped;
  }
  has_held_ = false;
}

void CapsuleSequencer::resetStream() {
  has_held_ = false;
  held_confirmed_ = false;
  last_span_q6_ = -1;
  last_raw_ = -1;
}

void CapsuleSequencer::reset() {
  resetStream();
  stats_ = SequencerStats{};
}

}  // namespace rplidar
}  // namespace orchard_plugins
