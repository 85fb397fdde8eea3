// RPLIDAR legacy EXPRESS_SCAN capsules (Slamtec protocol, "express scan data response").
//
// Request: 0xA5 0x82 0x05 <working_mode = 0 (legacy), work_flags (2 bytes), param (2 bytes)>
// and the XOR checksum. Response descriptor: 0xA5 0x5A, length 84, send mode multiple, data type
// 0x82. Then a stream of 84-byte capsules:
//   byte 0: 0xA << 4 | checksum[3:0]          (sync1 nibble 0xA)
//   byte 1: 0x5 << 4 | checksum[7:4]          (sync2 nibble 0x5)
//   byte 2-3: start_angle_q6[14:0] | S << 15, little-endian (omega = start_angle_q6 / 64 deg)
//   byte 4..83: 16 cabins of 5 bytes:
//     byte 0-1: distance1[13:0] << 2 | dtheta1[5:4]   little-endian, distance in mm (0 = invalid)
//     byte 2-3: distance2[13:0] << 2 | dtheta2[5:4]
//     byte 4:   dtheta2[3:0] << 4 | dtheta1[3:0]
//   checksum = XOR of bytes 2..83.
// dtheta is the angle compensation of a sample: 6 bits, q3 fixed point [deg/8], the top bit the
// sign (two's complement, so -4.000 .. +3.875 deg).
//
// The 32 samples of capsule i lie between its start angle omega_i and the next capsule's
// omega_{i+1}; sample k (0..31, in time order) is at
//   theta_k = omega_i + AngleDiff(omega_i, omega_{i+1}) * k / 32 - dtheta_k
// with AngleDiff(a, b) = b - a, or 360 + b - a when a > b. So a capsule is decoded only once its
// successor arrived (CapsuleSequencer holds one capsule back). S = 1 marks the first capsule of a
// new express scan (after the request, or when the device restarted its angle estimate): the
// capsule before it cannot be interpolated and is dropped.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace orchard_plugins {
namespace rplidar {

struct ScanSample;  // rplidar_protocol.h

constexpr std::size_t kCapsuleSize = 84;          ///< [bytes] one legacy express capsule
constexpr std::size_t kCabinsPerCapsule = 16;     ///< cabins per capsule
constexpr std::size_t kSamplesPerCapsule = 32;    ///< two samples per cabin
constexpr std::uint8_t kCapsuleSync1 = 0xA;       ///< high nibble of byte 0
constexpr std::uint8_t kCapsuleSync2 = 0x5;       ///< high nibble of byte 1
constexpr std::uint16_t kCapsuleMaxDistanceMm = 0x3FFF;  ///< [mm] 14-bit distance field
constexpr int kDthetaMinQ3 = -32;                 ///< [deg/8] smallest angle compensation
constexpr int kDthetaMaxQ3 = 31;                  ///< [deg/8] largest angle compensation
/// Quality given to express samples with a return (capsules carry none; as Slamtec's SDK).
constexpr std::uint8_t kExpressQuality = 47;

/// One decoded capsule in the device's units.
struct ExpressCapsule {
  std::uint16_t start_angle_q6 = 0;  ///< [deg/64] omega of the capsule, 0..23039
  bool start = false;                ///< S: first capsule of a new express scan
  std::array<std::uint16_t, kSamplesPerCapsule> distance_mm{};  ///< [mm] 0 = no return
  std::array<std::int8_t, kSamplesPerCapsule> dtheta_q3{};      ///< [deg/8] -32..31
};

/// XOR checksum of a capsule (bytes 2..83).
std::uint8_t capsuleChecksum(const std::uint8_t* b);
/// True when the 84 bytes pass the sync nibbles, the checksum and start_angle_q6 < 360 deg.
bool capsuleLooksValid(const std::uint8_t* b);
/// Decode 84 bytes without checking them (see capsuleLooksValid).
ExpressCapsule decodeCapsule(const std::uint8_t* b);
/// Append the 84 bytes of a capsule (checksum computed) to `out`. Distances are clipped to 14
/// bits, dtheta to -32..31, the start angle to 15 bits.
void encodeCapsule(const ExpressCapsule& c, std::vector<std::uint8_t>& out);
/// AngleDiff of the protocol in deg/64: b - a, or 360 deg + b - a when a > b.
int angleDiffQ6(std::uint16_t a_q6, std::uint16_t b_q6);

/// Counters of a CapsuleSequencer; they only grow (until reset()).
struct SequencerStats {
  std::uint64_t capsules_in = 0;        ///< capsules pushed
  std::uint64_t capsules_expanded = 0;  ///< capsules turned into 32 samples
  std::uint64_t capsules_estimated = 0; ///< of those, expanded with an estimated span (no successor)
  std::uint64_t capsules_dropped = 0;   ///< capsules whose samples could not be placed
};

/// Turns a sequence of capsules into samples: holds one capsule back until its successor gives
/// the span, sets the start flag of a sample when its raw (uncompensated) angle is below the
/// previous sample's (the protocol's "new scan" rule), and handles gaps:
/// - push(c, gap) with gap 0: c directly follows the held capsule; gap n > 0: n capsules in
///   between were lost but their byte slots were intact (the span is divided by n + 1);
///   gap < 0: unknown (after a resynchronisation), the held capsule is finished by breakSequence().
/// - breakSequence(): the held capsule has no successor; it is expanded with the last measured
///   span when it was itself confirmed (directly preceded by a capsule or a descriptor) and a
///   span is known, else dropped.
class CapsuleSequencer {
 public:
  /// A capsule that passed its checks; appends the samples it completed to `out`.
  void push(const ExpressCapsule& c, int gap, std::vector<ScanSample>& out);
  /// See the class comment; appends samples to `out`.
  void breakSequence(std::vector<ScanSample>& out);
  /// Forget the held capsule, the span and the angle history (a new stream); counters kept.
  void resetStream();
  /// Forget everything including counters.
  void reset();
  /// True while a capsule waits for its successor.
  bool holding() const { return has_held_; }
  const SequencerStats& stats() const { return stats_; }

 private:
  void expand(const ExpressCapsule& c, int span_q6, std::vector<ScanSample>& out);

  ExpressCapsule held_;
  bool has_held_ = false;
  bool held_confirmed_ = false;  ///< the held capsule followed a capsule or a descriptor directly
  int last_span_q6_ = -1;        ///< [deg/64] span of the last interpolated capsule, -1 unknown
  long last_raw_ = -1;           ///< [deg/64/32] raw angle of the last emitted sample, -1 unknown
  SequencerStats stats_;
};

}  // namespace rplidar
}  // namespace orchard_plugins
