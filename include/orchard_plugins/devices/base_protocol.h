// STM32 chassis serial protocol: framing, messages and a streaming decoder.
//
// Frame (all multi-byte fields little-endian), documented for firmware in docs/stm32_protocol.md:
//
//   0xAA 0x55 | LEN | TYPE | SEQ | PAYLOAD (LEN bytes) | CRC16 (2 bytes, low byte first)
//
// LEN counts payload bytes only (0..kMaxPayload). The CRC is CRC-16/CCITT-FALSE (poly 0x1021,
// init 0xFFFF, no reflection, no final xor; check value 0x29B1 for ASCII "123456789") over LEN,
// TYPE, SEQ and PAYLOAD. SEQ is a free-running counter of the sender (0..255), so the receiver
// can count lost frames. Types 0x01..0x7F go host -> chassis, 0x81..0xFF chassis -> host.
#pragma once

#include "orchard_plugins/call_mutex.h"
#include <cstddef>
#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

namespace orchard_plugins {
namespace base {

constexpr std::uint8_t kSof1 = 0xAA;
constexpr std::uint8_t kSof2 = 0x55;
constexpr std::size_t kHeaderSize = 5;    ///< [bytes] SOF1 SOF2 LEN TYPE SEQ
constexpr std::size_t kCrcSize = 2;       ///< [bytes]
constexpr std::size_t kMaxPayload = 64;   ///< [bytes] larger LEN values are framing errors

/// Message type codes.
namespace msg {
constexpr std::uint8_t kWheelCommand = 0x01;  ///< host: wheel speed set-points
constexpr std::uint8_t kHeartbeat = 0x02;     ///< host: keep-alive with the host clock
constexpr std::uint8_t kEStop = 0x03;         ///< host: engage / release the emergency stop
constexpr std::uint8_t kConfig = 0x04;        ///< host: chassis watchdog timeout
constexpr std::uint8_t kWheelState = 0x81;    ///< chassis: encoder ticks and measured speeds
constexpr std::uint8_t kBattery = 0x82;       ///< chassis: battery voltage, current, charge
constexpr std::uint8_t kStatus = 0x83;        ///< chassis: heartbeat with fault flags, counters
}  // namespace msg

/// Bits of StatusReport::fault_flags.
namespace fault {
constexpr std::uint16_t kEStop = 1u << 0;            ///< emergency stop engaged (input or host)
constexpr std::uint16_t kWatchdog = 1u << 1;         ///< no command within the watchdog: wheels held at 0
constexpr std::uint16_t kLeftMotor = 1u << 2;        ///< left motor driver fault
constexpr std::uint16_t kRightMotor = 1u << 3;       ///< right motor driver fault
constexpr std::uint16_t kOverCurrent = 1u << 4;      ///< current limit hit
constexpr std::uint16_t kUnderVoltage = 1u << 5;     ///< battery below its cut-off
constexpr std::uint16_t kOverTemperature = 1u << 6;  ///< driver or motor too hot
constexpr std::uint16_t kCommandClipped = 1u << 7;   ///< a set-point beyond the chassis limit was clipped
}  // namespace fault

/// Host -> chassis: wheel speed set-points (REP 103: positive drives forward).
struct WheelCommand {
  std::int16_t left_mm_s = 0;   ///< [mm/s]
  std::int16_t right_mm_s = 0;  ///< [mm/s]
};
/// Host -> chassis: keep-alive; also resets the chassis watchdog.
struct Heartbeat {
  std::uint32_t host_time_ms = 0;  ///< [ms] host clock, wraps
};
/// Host -> chassis: emergency stop request (the chassis' own e-stop input is ORed with it).
struct EStop {
  std::uint8_t engaged = 0;  ///< 1 engage, 0 release
};
/// Host -> chassis: configuration.
struct Config {
  std::uint16_t watchdog_ms = 0;  ///< [ms] chassis command watchdog, 0 = firmware default (300 ms)
};
/// Chassis -> host: wheel feedback (sent at 50 Hz).
struct WheelState {
  std::uint32_t time_ms = 0;     ///< [ms] chassis clock at the encoder read, wraps
  std::int32_t left_ticks = 0;   ///< [ticks] cumulative, wraps (use differences)
  std::int32_t right_ticks = 0;  ///< [ticks]
  std::int16_t left_mm_s = 0;    ///< [mm/s] measured
  std::int16_t right_mm_s = 0;   ///< [mm/s]
};
/// Chassis -> host: battery (sent at 1 Hz).
struct Battery {
  std::uint16_t voltage_mv = 0;  ///< [mV]
  std::int16_t current_ma = 0;   ///< [mA] positive = discharging
  std::uint8_t percentage = 255; ///< [%] 0..100, 255 = unknown
};
/// Chassis -> host: status heartbeat (sent at 10 Hz).
struct StatusReport {
  std::uint32_t uptime_ms = 0;      ///< [ms]
  std::uint16_t fault_flags = 0;    ///< fault::* bits
  std::uint16_t rx_crc_errors = 0;  ///< frames the chassis rejected, wraps
  std::uint16_t rx_frames = 0;      ///< frames the chassis accepted, wraps
};

/// A decoded message; std::monostate for an unknown type or a payload of the wrong size.
using Message = std::variant<std::monostate, WheelCommand, Heartbeat, EStop, Config, WheelState,
                             Battery, StatusReport>;

/// Payload size of a known message type, nullopt when unknown.
std::optional<std::size_t> payloadSize(std::uint8_t type);

/// A CRC-checked frame.
struct Frame {
  std::uint8_t type = 0;
  std::uint8_t seq = 0;
  std::vector<std::uint8_t> payload;
  Message message;  ///< parsed payload
};

/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, refin/refout false, xorout 0).
std::uint16_t crc16CcittFalse(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0xFFFF);

/// Any frame of type `type` (also unknown types, for fault injection). Throws
/// std::invalid_argument for a payload longer than kMaxPayload, which no receiver accepts
/// (a frame with a larger LEN, for a decoder test, is written byte by byte).
std::vector<std::uint8_t> encodeFrame(std::uint8_t type, std::uint8_t seq,
                                      const std::vector<std::uint8_t>& payload);
std::vector<std::uint8_t> encode(const WheelCommand& m, std::uint8_t seq);
std::vector<std::uint8_t> encode(const Heartbeat& m, std::uint8_t seq);
std::vector<std::uint8_t> encode(const EStop& m, std::uint8_t seq);
std::vector<std::uint8_t> encode(const Config& m, std::uint8_t seq);
std::vector<std::uint8_t> encode(const WheelState& m, std::uint8_t seq);
std::vector<std::uint8_t> encode(const Battery& m, std::uint8_t seq);
std::vector<std::uint8_t> encode(const StatusReport& m, std::uint8_t seq);

/// Parse a payload by type; monostate when the type is unknown or the size is wrong.
Message parseMessage(std::uint8_t type, const std::uint8_t* payload, std::size_t size);

/// Counters of a FrameDecoder; they only grow (until reset()).
struct DecoderStats {
  std::uint64_t bytes_in = 0;        ///< bytes fed
  std::uint64_t frames = 0;          ///< frames with a good CRC
  std::uint64_t crc_errors = 0;      ///< complete candidate frames whose CRC failed
  std::uint64_t length_errors = 0;   ///< headers with LEN > kMaxPayload
  std::uint64_t bytes_dropped = 0;   ///< bytes skipped while searching or resynchronising
  std::uint64_t unknown_types = 0;   ///< good frames of an unknown type (still emitted)
  std::uint64_t payload_errors = 0;  ///< good frames of a known type with a wrong LEN
  std::uint64_t seq_gaps = 0;        ///< frames missing according to SEQ (sum of gaps)
};

/// Streaming frame decoder with resynchronisation.
///
/// Bytes before 0xAA 0x55 are dropped. A header with LEN > kMaxPayload, or a complete candidate
/// whose CRC fails, costs one byte: the search restarts at the byte after the bad SOF, so a
/// truncated frame followed by a good one loses only the truncated one. A frame is emitted as
/// soon as its last CRC byte arrives.
class FrameDecoder {
 public:
  /// The per-object lock of a caller sharing this object between threads (see call_mutex.h);
  /// the Python bindings hold it for every call. Separate objects never contend.
  std::mutex& callMutex() const { return call_mutex_.m; }
  /// Feed bytes; appends completed frames to `out` (not cleared).
  void feed(const std::uint8_t* data, std::size_t size, std::vector<Frame>& out);
  /// Drop buffered bytes (after a reconnect); counters are kept.
  void resetStream();
  /// Drop everything including counters.
  void reset();
  const DecoderStats& stats() const { return stats_; }
  /// Bytes buffered and not yet decided on.
  std::size_t pending() const { return buffer_.size(); }

 private:
  std::vector<std::uint8_t> buffer_;
  DecoderStats stats_;
  bool have_seq_ = false;
  std::uint8_t last_seq_ = 0;
  CallMutex call_mutex_;
};

}  // namespace base
}  // namespace orchard_plugins
