// STM32 chassis protocol: see base_protocol.h and docs/stm32_protocol.md.
#include "orchard_plugins/devices/base_protocol.h"

#include <array>
#include <stdexcept>

namespace orchard_plugins {
namespace base {

namespace {

// Table of CRC-16/CCITT-FALSE (MSB first, poly 0x1021), built once at start-up.
std::array<std::uint16_t, 256> makeCrcTable() {
  std::array<std::uint16_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    std::uint16_t c = static_cast<std::uint16_t>(i << 8);
    for (int k = 0; k < 8; ++k) c = static_cast<std::uint16_t>((c & 0x8000) ? (c << 1) ^ 0x1021 : (c << 1));
    t[i] = c;
  }
  return t;
}
const std::array<std::uint16_t, 256> kCrcTable = makeCrcTable();

// Little-endian writer / reader of the payload fields.
struct Writer {
  std::vector<std::uint8_t> bytes;
  void u8(std::uint8_t v) { bytes.push_back(v); }
  void u16(std::uint16_t v) {
    bytes.push_back(static_cast<std::uint8_t>(v & 0xFF));
    bytes.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<std::uint8_t>((v >> (8 * k)) & 0xFF));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
};
struct Reader {
  const std::uint8_t* p;
  std::uint8_t u8() { return *p++; }
  std::uint16_t u16() {
    const std::uint16_t v = static_cast<std::uint16_t>(p[0] | (p[1] << 8));
    p += 2;
    return v;
  }
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::uint32_t u32() {
    const std::uint32_t v = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                            (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
    p += 4;
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
};

}  // namespace

std::uint16_t crc16CcittFalse(const std::uint8_t* data, std::size_t size, std::uint16_t crc) {
  for (std::size_t i = 0; i < size; ++i)
    crc = static_cast<std::uint16_t>((crc << 8) ^ kCrcTable[((crc >> 8) ^ data[i]) & 0xFF]);
  return crc;
}

std::optional<std::size_t> payloadSize(std::uint8_t type) {
  switch (type) {
    case msg::kWheelCommand: return 4;
    case msg::kHeartbeat: return 4;
    case msg::kEStop: return 1;
    case msg::kConfig: return 2;
    case msg::kWheelState: return 16;
    case msg::kBattery: return 5;
    case msg::kStatus: return 10;
    default: return std::nullopt;
  }
}

std::vector<std::uint8_t> encodeFrame(std::uint8_t type, std::uint8_t seq,
                                      const std::vector<std::uint8_t>& payload) {
  if (payload.size() > kMaxPayload)
    throw std::invalid_argument("base frame payload of " + std::to_string(payload.size()) +
                                " bytes exceeds the protocol's maximum of " + std::to_string(kMaxPayload) +
                                " bytes (MAX_PAYLOAD)");
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderSize + payload.size() + kCrcSize);
  out.push_back(kSof1);
  out.push_back(kSof2);
  out.push_back(static_cast<std::uint8_t>(payload.size()));
  out.push_back(type);
  out.push_back(seq);
  out.insert(out.end(), payload.begin(), payload.end());
  const std::uint16_t crc = crc16CcittFalse(out.data() + 2, out.size() - 2);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  return out;
}

std::vector<std::uint8_t> encode(const WheelCommand& m, std::uint8_t seq) {
  Writer w;
  w.i16(m.left_mm_s);
  w.i16(m.right_mm_s);
  return encodeFrame(msg::kWheelCommand, seq, w.bytes);
}
std::vector<std::uint8_t> encode(const Heartbeat& m, std::uint8_t seq) {
  Writer w;
  w.u32(m.host_time_ms);
  return encodeFrame(msg::kHeartbeat, seq, w.bytes);
}
std::vector<std::uint8_t> encode(const EStop& m, std::uint8_t seq) {
  Writer w;
  w.u8(m.engaged ? 1 : 0);
  return encodeFrame(msg::kEStop, seq, w.bytes);
}
std::vector<std::uint8_t> encode(const Config& m, std::uint8_t seq) {
  Writer w;
  w.u16(m.watchdog_ms);
  return encodeFrame(msg::kConfig, seq, w.bytes);
}
std::vector<std::uint8_t> encode(const WheelState& m, std::uint8_t seq) {
  Writer w;
  w.u32(m.time_ms);
  w.i32(m.left_ticks);
  w.i32(m.right_ticks);
  w.i16(m.left_mm_s);
  w.i16(m.right_mm_s);
  return encodeFrame(msg::kWheelState, seq, w.bytes);
}
std::vector<std::uint8_t> encode(const Battery& m, std::uint8_t seq) {
  Writer w;
  w.u16(m.voltage_mv);
  w.i16(m.current_ma);
  w.u8(m.percentage);
  return encodeFrame(msg::kBattery, seq, w.bytes);
}
std::vector<std::uint8_t> encode(const StatusReport& m, std::uint8_t seq) {
  Writer w;
  w.u32(m.uptime_ms);
  w.u16(m.fault_flags);
  w.u16(m.rx_crc_errors);
  w.u16(m.rx_frames);
  return encodeFrame(msg::kStatus, seq, w.bytes);
}

Message parseMessage(std::uint8_t type, const std::uint8_t* payload, std::size_t size) {
  const std::optional<std::size_t> expected = payloadSize(type);
  if (!expected || *expected != size || (size > 0 && payload == nullptr)) return std::monostate{};
  Reader r{payload};
  switch (type) {
    case msg::kWheelCommand: {
      WheelCommand m;
      m.left_mm_s = r.i16();
      m.right_mm_s = r.i16();
      return m;
    }
    case msg::kHeartbeat: return Heartbeat{r.u32()};
    case msg::kEStop: return EStop{static_cast<std::uint8_t>(r.u8() ? 1 : 0)};
    case msg::kConfig: return Config{r.u16()};
    case msg::kWheelState: {
      WheelState m;
      m.time_ms = r.u32();
      m.left_ticks = r.i32();
      m.right_ticks = r.i32();
      m.left_mm_s = r.i16();
      m.right_mm_s = r.i16();
      return m;
    }
    case msg::kBattery: {
      Battery m;
      m.voltage_mv = r.u16();
      m.current_ma = r.i16();
      m.percentage = r.u8();
      return m;
    }
    case msg::kStatus: {
      StatusReport m;
      m.uptime_ms = r.u32();
      m.fault_flags = r.u16();
      m.rx_crc_errors = r.u16();
      m.rx_frames = r.u16();
      return m;
    }
    default: return std::monostate{};
  }
}

void FrameDecoder::resetStream() {
  buffer_.clear();
  have_seq_ = false;
}

void FrameDecoder::reset() {
  resetStream();
  stats_ = DecoderStats{};
}

void FrameDecoder::feed(const std::uint8_t* data, std::size_t size, std::vector<Frame>& out) {
  if (data != nullptr && size > 0) {
    stats_.bytes_in += size;
    buffer_.insert(buffer_.end(), data, data + size);
  }
  std::size_t head = 0;
  const std::size_t end = buffer_.size();
  while (head < end) {
    const std::uint8_t* b = buffer_.data() + head;
    const std::size_t avail = end - head;
    // Search SOF1 SOF2; a lone trailing SOF1 is kept.
    if (b[0] != kSof1 || (avail >= 2 && b[1] != kSof2)) {
      ++head;
      ++stats_.bytes_dropped;
      continue;
    }
    if (avail < kHeaderSize) break;
    const std::size_t len = b[2];
    if (len > kMaxPayload) {
      ++stats_.length_errors;
      ++stats_.bytes_dropped;
      ++head;
      continue;
    }
    const std::size_t total = kHeaderSize + len + kCrcSize;
    if (avail < total) break;
    const std::uint16_t crc = crc16CcittFalse(b + 2, 3 + len);
    const std::uint16_t got = static_cast<std::uint16_t>(b[total - 2] | (b[total - 1] << 8));
    if (crc != got) {
      ++stats_.crc_errors;
      ++stats_.bytes_dropped;
      ++head;
      continue;
    }
    Frame f;
    f.type = b[3];
    f.seq = b[4];
    f.payload.assign(b + kHeaderSize, b + kHeaderSize + len);
    f.message = parseMessage(f.type, f.payload.data(), f.payload.size());
    if (std::holds_alternative<std::monostate>(f.message)) {
      if (payloadSize(f.type)) {
        ++stats_.payload_errors;
      } else {
        ++stats_.unknown_types;
      }
    }
    if (have_seq_) stats_.seq_gaps += static_cast<std::uint8_t>(f.seq - last_seq_ - 1);
    have_seq_ = true;
    last_seq_ = f.seq;
    ++stats_.frames;
    out.push_back(std::move(f));
    head += total;
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(head));
}

}  // namespace base
}  // namespace orchard_plugins
