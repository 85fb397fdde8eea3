// RPLIDAR A1 serial protocol codec (Slamtec's documented protocol, 115200 baud, 8N1).
//
// Host -> device: a request is 0xA5, a command byte and, for commands with bit 7 set, a payload
// size byte, the payload and an XOR checksum of every byte before it.
// Device -> host: a response descriptor 0xA5 0x5A, a 32-bit little-endian word (bits 0-29 the
// response length in bytes, bits 30-31 the send mode: 0 single response, 1 multiple responses)
// and a data-type byte, followed by the response data.
// Legacy EXPRESS_SCAN data (type 0x82) is a stream of 84-byte capsules: see rplidar_express.h.
// Scan data (SCAN / FORCE_SCAN, data type 0x81) is a stream of 5-byte samples:
//   byte 0: quality[5:0] << 2 | !S << 1 | S      (S = first sample of a new revolution)
//   byte 1: angle_q6[6:0] << 1 | C               (C, the check bit, is always 1)
//   byte 2: angle_q6[14:7]                       (angle = angle_q6 / 64 degrees, clockwise)
//   byte 3-4: distance_q2, little-endian         (distance = distance_q2 / 4 mm, 0 = invalid)
//
// Nothing in here knows about serial ports or time: the decoders take bytes, the encoders return
// bytes, so the same code serves the driver, the device emulator, the tests and the fuzzer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "orchard_plugins/call_mutex.h"
#include "orchard_plugins/devices/rplidar_express.h"

namespace orchard_plugins {
namespace rplidar {

/// Request start byte and response descriptor sync bytes.
constexpr std::uint8_t kRequestStart = 0xA5;
constexpr std::uint8_t kDescriptorSync1 = 0xA5;
constexpr std::uint8_t kDescriptorSync2 = 0x5A;
constexpr std::size_t kDescriptorSize = 7;  ///< [bytes] sync (2) + length/mode (4) + type (1)
constexpr std::size_t kSampleSize = 5;      ///< [bytes] one SCAN sample
constexpr std::uint16_t kMaxAngleQ6 = 360 * 64;  ///< angle_q6 of a valid sample is below this

/// Request command bytes.
namespace cmd {
constexpr std::uint8_t kStop = 0x25;
constexpr std::uint8_t kReset = 0x40;
constexpr std::uint8_t kScan = 0x20;
constexpr std::uint8_t kForceScan = 0x21;
constexpr std::uint8_t kExpressScan = 0x82;
constexpr std::uint8_t kGetInfo = 0x50;
constexpr std::uint8_t kGetHealth = 0x52;
constexpr std::uint8_t kGetSampleRate = 0x59;
}  // namespace cmd

/// Response data types (last byte of a descriptor).
namespace resp {
constexpr std::uint8_t kScan = 0x81;         ///< SCAN and FORCE_SCAN: 5-byte samples, multiple
constexpr std::uint8_t kExpressScan = 0x82;  ///< legacy EXPRESS_SCAN capsules (84 bytes), multiple
constexpr std::uint8_t kInfo = 0x04;         ///< GET_INFO: 20 bytes, single
constexpr std::uint8_t kHealth = 0x06;       ///< GET_HEALTH: 3 bytes, single
constexpr std::uint8_t kSampleRate = 0x15;   ///< GET_SAMPLERATE: 4 bytes, single
}  // namespace resp

/// Send modes of a descriptor (bits 30-31 of its length word).
enum class SendMode : std::uint8_t { kSingle = 0, kMultiple = 1 };

/// Health status codes of GET_HEALTH.
enum class HealthStatus : std::uint8_t { kGood = 0, kWarning = 1, kError = 2 };

/// A response descriptor.
struct Descriptor {
  std::uint32_t length = 0;             ///< [bytes] size of one response (of each, when multiple)
  SendMode mode = SendMode::kSingle;    ///< single or multiple responses
  std::uint8_t type = 0;                ///< data type (resp::*)
  bool operator==(const Descriptor& o) const {
    return length == o.length && mode == o.mode && type == o.type;
  }
};

/// The descriptor the device sends for a known data type (SCAN, INFO, HEALTH, ...); nullopt
/// for an unknown type.
std::optional<Descriptor> knownDescriptor(std::uint8_t type);

/// One decoded scan sample in the device's raw units.
struct ScanSample {
  std::uint16_t angle_q6 = 0;     ///< [deg/64] clockwise, 0..23039
  std::uint16_t distance_q2 = 0;  ///< [mm/4] 0 = no return
  std::uint8_t quality = 0;       ///< 0..63 (6 bits)
  std::uint8_t start = 0;         ///< 1 on the first sample of a revolution
};

/// Payload of a legacy EXPRESS_SCAN request (working mode 0, no flags, no parameter).
std::vector<std::uint8_t> expressScanPayload();
/// Firmware (major, minor) from which a device supports legacy EXPRESS_SCAN: 1.17, the version
/// Slamtec's SDK checks in GET_INFO before it sends the request.
constexpr std::uint8_t kExpressMinFirmwareMajor = 1;
constexpr std::uint8_t kExpressMinFirmwareMinor = 17;

/// GET_INFO payload (20 bytes).
struct DeviceInfo {
  std::uint8_t model = 0;
  std::uint8_t firmware_minor = 0;
  std::uint8_t firmware_major = 0;
  std::uint8_t hardware = 0;
  std::uint8_t serial[16] = {0};
  /// Serial number as 32 upper-case hexadecimal digits.
  std::string serialHex() const;
  /// True when the firmware is at least 1.17 (kExpressMinFirmware*): legacy EXPRESS_SCAN.
  bool supportsExpressScan() const;
};

/// GET_HEALTH payload (3 bytes).
struct DeviceHealth {
  HealthStatus status = HealthStatus::kGood;
  std::uint16_t error_code = 0;
};

/// GET_SAMPLERATE payload (4 bytes).
struct SampleRate {
  std::uint16_t standard_us = 0;  ///< [us] time per sample in SCAN mode
  std::uint16_t express_us = 0;   ///< [us] time per sample in EXPRESS_SCAN mode
};

// ---------------------------------------------------------------------------------------------
// Encoders (host requests; device responses, used by the emulator and the tests)

/// A request: 0xA5 cmd, plus size, payload and XOR checksum when the payload is not empty.
std::vector<std::uint8_t> encodeRequest(std::uint8_t command,
                                        const std::vector<std::uint8_t>& payload = {});
/// The 7-byte descriptor.
std::vector<std::uint8_t> encodeDescriptor(const Descriptor& d);
/// Append one 5-byte sample to `out`; quality is clipped to 6 bits, angle_q6 to 15 bits.
void encodeSample(const ScanSample& s, std::vector<std::uint8_t>& out);
std::vector<std::uint8_t> encodeInfo(const DeviceInfo& info);
std::vector<std::uint8_t> encodeHealth(const DeviceHealth& health);
std::vector<std::uint8_t> encodeSampleRate(const SampleRate& rate);

// Payload parsers: nullopt when the size is wrong (or the health status is not 0, 1, 2).
std::optional<DeviceInfo> parseInfo(const std::uint8_t* data, std::size_t size);
std::optional<DeviceHealth> parseHealth(const std::uint8_t* data, std::size_t size);
std::optional<SampleRate> parseSampleRate(const std::uint8_t* data, std::size_t size);

/// True when the 5 bytes look like a sample: S != !S, C == 1 and angle_q6 < 360 deg.
bool sampleLooksValid(const std::uint8_t* b);
/// Decode 5 bytes without checking them (see sampleLooksValid).
ScanSample decodeSample(const std::uint8_t* b);

// ---------------------------------------------------------------------------------------------
// Streaming decoder of the device -> host byte stream

/// Counters of a Decoder; they only grow (until reset()).
struct DecoderStats {
  std::uint64_t bytes_in = 0;           ///< bytes fed
  std::uint64_t samples = 0;            ///< scan samples emitted
  std::uint64_t descriptors = 0;        ///< response descriptors accepted
  std::uint64_t responses = 0;          ///< single responses (INFO, HEALTH, ...) completed
  std::uint64_t bytes_dropped = 0;      ///< bytes skipped while searching or resynchronising
  std::uint64_t check_failures = 0;     ///< times an in-sync sample failed its checks (resyncs)
  std::uint64_t unknown_descriptors = 0;///< descriptors of an unsupported type or size, skipped
  std::uint64_t capsules = 0;           ///< express capsules that passed their checks (84 bytes each)
  std::uint64_t capsule_failures = 0;   ///< in-sync capsules that failed sync nibbles / checksum
  std::uint64_t express_samples = 0;    ///< samples emitted from capsules (included in `samples`)
  std::uint64_t capsules_estimated = 0; ///< capsules expanded with the last span (successor lost)
  std::uint64_t capsules_dropped = 0;   ///< checked capsules whose samples could not be placed
};

/// A completed single response (after its descriptor).
struct Response {
  std::uint8_t type = 0;               ///< data type of the descriptor
  std::vector<std::uint8_t> payload;   ///< exactly descriptor.length bytes
};

/// Everything one feed() produced, in stream order per kind.
struct DecodeOutput {
  std::vector<ScanSample> samples;
  std::vector<Response> responses;
  std::vector<Descriptor> descriptors;
  void clear() {
    samples.clear();
    responses.clear();
    descriptors.clear();
  }
};

/// Streaming decoder: descriptors, single responses, 5-byte scan samples and express capsules.
///
/// States: searching for a descriptor; reading a single response; in a scan stream; in an
/// express stream. In the scan stream a sample is emitted only when it passes
/// sampleLooksValid() AND the 5 bytes after it also do (one sample of look-ahead, so a sample is
/// held back until its successor arrives). A failure drops one byte and resynchronises at the
/// next offset where two consecutive samples pass, so garbage, a lost byte or a flipped check bit
/// costs the broken sample (and at most the bytes that could not be aligned), counted in
/// DecoderStats. A new descriptor inside a scan stream (the host re-issued a request) is
/// recognised when it is a known descriptor.
///
/// In the express stream (descriptor type 0x82) each 84-byte capsule must pass
/// capsuleLooksValid(); the CapsuleSequencer turns capsules into samples (one capsule held back
/// for the interpolation). A capsule that fails in sync is dropped whole when the capsule after
/// it is valid (a corrupted capsule: one capsule_failure, 84 bytes dropped, the span across the
/// gap halved); otherwise bytes were lost or inserted, the held capsule is finished with the last
/// span, and the decoder drops one byte at a time until a capsule passes again. Multiple-response
/// streams of other types are not decoded: their descriptor is reported and their bytes counted
/// as dropped.
class Decoder {
 public:
  /// The per-object lock of a caller sharing this object between threads (see call_mutex.h);
  /// the Python bindings hold it for every call. Separate objects never contend.
  std::mutex& callMutex() const { return call_mutex_.m; }
  /// Largest single response accepted from an unknown descriptor.
  static constexpr std::uint32_t kMaxSingleResponse = 256;  ///< [bytes]

  /// Feed bytes; appends what they completed to `out` (which is not cleared).
  void feed(const std::uint8_t* data, std::size_t size, DecodeOutput& out);
  /// Forget buffered bytes and state (after a reconnect or a STOP); counters are kept.
  void resetStream();
  /// Forget everything including counters.
  void reset();
  /// Put the decoder directly into the scan stream state (as if a SCAN descriptor was seen).
  void assumeScanStream();
  const DecoderStats& stats() const { return stats_; }
  /// True while in a SCAN sample stream.
  bool inScanStream() const { return state_ == State::kScan; }
  /// True while in a legacy EXPRESS_SCAN capsule stream.
  bool inExpressStream() const { return state_ == State::kExpress; }
  /// Bytes buffered and not yet decided on (a capsule held for interpolation is not counted).
  std::size_t pending() const { return buffer_.size() - head_; }

 private:
  enum class State { kSearch, kSingle, kScan, kExpress, kOtherStream };
  void process(DecodeOutput& out);
  bool processExpress(DecodeOutput& out);
  bool tryDescriptor(bool known_only, DecodeOutput& out);
  void dropBytes(std::size_t n);
  void compact();

  State state_ = State::kSearch;
  Descriptor current_;
  bool in_sync_ = false;  ///< scan / express stream aligned (the last accepted item was valid)
  int capsule_gap_ = 0;   ///< express: broken capsules skipped since the last valid one
  CapsuleSequencer sequencer_;
  std::vector<std::uint8_t> buffer_;
  std::size_t head_ = 0;  ///< first unconsumed byte of buffer_
  DecoderStats stats_;
  CallMutex call_mutex_;
};

// ---------------------------------------------------------------------------------------------
// Device side: request decoder (used by the emulator and tests)

/// A decoded request.
struct Request {
  std::uint8_t command = 0;
  std::vector<std::uint8_t> payload;
};

/// Counters of a RequestDecoder.
struct RequestDecoderStats {
  std::uint64_t requests = 0;         ///< requests decoded
  std::uint64_t bytes_dropped = 0;    ///< bytes skipped before a 0xA5
  std::uint64_t checksum_errors = 0;  ///< payload requests with a wrong checksum, dropped
};

/// Decodes host requests; a payload request with a bad checksum is dropped and counted.
class RequestDecoder {
 public:
  void feed(const std::uint8_t* data, std::size_t size, std::vector<Request>& out);
  const RequestDecoderStats& stats() const { return stats_; }

 private:
  std::vector<std::uint8_t> buffer_;
  RequestDecoderStats stats_;
};

// ---------------------------------------------------------------------------------------------
// LaserScan assembly with the conventions of the common ROS rplidar driver

/// Parameters of scan assembly (names as the ROS node's private parameters).
struct ScanBuildParams {
  bool inverted = false;          ///< the lidar is mounted upside down
  bool angle_compensate = true;   ///< resample to fixed angular bins (360 * multiple)
  int angle_compensate_multiple = 1;  ///< bins per degree when angle_compensate
  double range_min = 0.15;        ///< [m] reported range_min
  double range_max = 12.0;        ///< [m] reported range_max (ranges are not clipped to it)
  /// Throws std::invalid_argument with the reason when a field is out of range.
  void validate() const;
};

/// Status of a buildScan() call.
enum class ScanStatus { kOk = 0, kTooFewSamples, kBadAngles };

/// One revolution as a sensor_msgs/LaserScan body (without header and timing).
struct LaserScanData {
  ScanStatus status = ScanStatus::kOk;
  std::string reason;            ///< why the scan was not built, empty when ok
  double angle_min = 0.0;        ///< [rad] ROS frame (counter-clockwise, x forward)
  double angle_max = 0.0;        ///< [rad]
  double angle_increment = 0.0;  ///< [rad]
  std::vector<float> ranges;     ///< [m], +inf for no return
  std::vector<float> intensities;///< quality (0..63)
  std::size_t samples_in = 0;    ///< samples of the revolution
  std::size_t samples_valid = 0; ///< samples with a return
};

/// Build a LaserScan from one revolution of samples (in device order).
///
/// The device measures clockwise angles; the ROS angle of a device angle t is pi - t, as in the
/// common rplidar_ros driver (and reversed ranges when `inverted`). With angle_compensate the
/// samples are binned to 360 * multiple fixed beams starting at device angle 0 (empty bins stay
/// +inf); without it, the ranges are the valid-to-valid span of raw samples with a uniform
/// increment. Returns status kTooFewSamples when fewer than two samples (or valid samples) exist,
/// kBadAngles when (without angle_compensate) the last valid angle is not above the first.
LaserScanData buildScan(const std::vector<ScanSample>& samples, const ScanBuildParams& params);
LaserScanData buildScan(const ScanSample* samples, std::size_t count, const ScanBuildParams& params);

}  // namespace rplidar
}  // namespace orchard_plugins
