#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "orchard_plugins/devices/base_protocol.h"

using namespace orchard_plugins::base;
using Bytes = std::vector<std::uint8_t>;

namespace {
std::vector<Frame> feedAll(FrameDecoder& d, const Bytes& b) {
  std::vector<Frame> out;
  d.feed(b.data(), b.size(), out);
  return out;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}
}  // namespace

TEST(Crc16, CcittFalseCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc16CcittFalse(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)), 0x29B1);
  EXPECT_EQ(crc16CcittFalse(nullptr, 0), 0xFFFF);  // init value, nothing processed
}

TEST(Encode, WheelCommandExactBytes) {
  // LEN 4, TYPE 1, SEQ 7, left 100 mm/s = 64 00, right -100 mm/s = 9C FF; CRC 0xC229 low first.
  const Bytes expected{0xAA, 0x55, 0x04, 0x01, 0x07, 0x64, 0x00, 0x9C, 0xFF, 0x29, 0xC2};
  EXPECT_EQ(encode(WheelCommand{100, -100}, 7), expected);
}

TEST(Encode, PayloadSizesMatchTable) {
  EXPECT_EQ(encode(WheelCommand{}, 0).size(), kHeaderSize + 4 + kCrcSize);
  EXPECT_EQ(encode(Heartbeat{}, 0).size(), kHeaderSize + 4 + kCrcSize);
  EXPECT_EQ(encode(EStop{}, 0).size(), kHeaderSize + 1 + kCrcSize);
  EXPECT_EQ(encode(Config{}, 0).size(), kHeaderSize + 2 + kCrcSize);
  EXPECT_EQ(encode(WheelState{}, 0).size(), kHeaderSize + 16 + kCrcSize);
  EXPECT_EQ(encode(Battery{}, 0).size(), kHeaderSize + 5 + kCrcSize);
  EXPECT_EQ(encode(StatusReport{}, 0).size(), kHeaderSize + 10 + kCrcSize);
  EXPECT_FALSE(payloadSize(0x7F).has_value());
}

TEST(Decoder, RoundTripsEveryMessage) {
  WheelState ws;
  ws.time_ms = 0xDEADBEEF;
  ws.left_ticks = -123456;
  ws.right_ticks = 2000000000;
  ws.left_mm_s = -321;
  ws.right_mm_s = 32767;
  Battery bat{24150, -1200, 87};
  StatusReport st{123456, fault::kEStop | fault::kWatchdog, 3, 65535};
  const Bytes stream = cat({encode(WheelCommand{-32768, 32767}, 1), encode(Heartbeat{42}, 2),
                            encode(EStop{1}, 3), encode(Config{250}, 4), encode(ws, 5),
                            encode(bat, 6), encode(st, 7)});
  FrameDecoder d;
  const auto frames = feedAll(d, stream);
  ASSERT_EQ(frames.size(), 7u);
  EXPECT_EQ(std::get<WheelCommand>(frames[0].message).left_mm_s, -32768);
  EXPECT_EQ(std::get<WheelCommand>(frames[0].message).right_mm_s, 32767);
  EXPECT_EQ(std::get<Heartbeat>(frames[1].message).host_time_ms, 42u);
  EXPECT_EQ(std::get<EStop>(frames[2].message).engaged, 1);
  EXPECT_EQ(std::get<Config>(frames[3].message).watchdog_ms, 250);
  const auto& ws2 = std::get<WheelState>(frames[4].message);
  EXPECT_EQ(ws2.time_ms, 0xDEADBEEFu);
  EXPECT_EQ(ws2.left_ticks, -123456);
  EXPECT_EQ(ws2.right_ticks, 2000000000);
  EXPECT_EQ(ws2.left_mm_s, -321);
  EXPECT_EQ(ws2.right_mm_s, 32767);
  const auto& b2 = std::get<Battery>(frames[5].message);
  EXPECT_EQ(b2.voltage_mv, 24150);
  EXPECT_EQ(b2.current_ma, -1200);
  EXPECT_EQ(b2.percentage, 87);
  const auto& s2 = std::get<StatusReport>(frames[6].message);
  EXPECT_EQ(s2.uptime_ms, 123456u);
  EXPECT_EQ(s2.fault_flags, fault::kEStop | fault::kWatchdog);
  EXPECT_EQ(s2.rx_crc_errors, 3);
  EXPECT_EQ(s2.rx_frames, 65535);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(frames[i].seq, i + 1);
  EXPECT_EQ(d.stats().frames, 7u);
  EXPECT_EQ(d.stats().bytes_dropped, 0u);
  EXPECT_EQ(d.stats().seq_gaps, 0u);
  EXPECT_EQ(d.stats().bytes_in, stream.size());
}

TEST(Decoder, ByteByByteEqualsWhole) {
  const Bytes stream = cat({encode(WheelCommand{5, 6}, 1), encode(Battery{1, 2, 3}, 2)});
  FrameDecoder d;
  std::vector<Frame> out;
  for (std::size_t i = 0; i < stream.size(); ++i) {
    d.feed(&stream[i], 1, out);
    // The first frame is complete exactly at its last CRC byte.
    if (i + 1 < 11) EXPECT_EQ(out.size(), 0u) << i;
    if (i + 1 == 11) EXPECT_EQ(out.size(), 1u);
  }
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(std::get<Battery>(out[1].message).percentage, 3);
  EXPECT_EQ(d.pending(), 0u);
}

TEST(Decoder, GarbageBeforeAndBetweenIsDroppedAndCounted) {
  const Bytes garbage{0x00, 0xAA, 0x13, 0x55, 0xAA};  // includes a false SOF1
  const Bytes stream = cat({garbage, encode(Heartbeat{1}, 1), garbage, encode(Heartbeat{2}, 2)});
  FrameDecoder d;
  const auto frames = feedAll(d, stream);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(std::get<Heartbeat>(frames[1].message).host_time_ms, 2u);
  EXPECT_EQ(d.stats().bytes_dropped, 10u);
  EXPECT_EQ(d.stats().crc_errors, 0u);
}

TEST(Decoder, TruncatedFrameCostsOnlyItself) {
  Bytes truncated = encode(WheelState{}, 1);
  truncated.resize(9);  // header + 4 payload bytes, then the sender reset
  const Bytes stream = cat({truncated, encode(Heartbeat{7}, 2), encode(Heartbeat{8}, 3)});
  FrameDecoder d;
  const auto frames = feedAll(d, stream);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(std::get<Heartbeat>(frames[0].message).host_time_ms, 7u);
  EXPECT_EQ(std::get<Heartbeat>(frames[1].message).host_time_ms, 8u);
  EXPECT_EQ(d.stats().crc_errors, 1u);  // the truncated candidate swallowed bytes and failed once
  EXPECT_EQ(d.stats().bytes_dropped, 9u);
}

TEST(Decoder, WrongCrcIsRejected) {
  Bytes bad = encode(WheelCommand{1000, 1000}, 9);
  bad[6] ^= 0x01;  // one payload bit flipped
  const Bytes stream = cat({bad, encode(WheelCommand{0, 0}, 10)});
  FrameDecoder d;
  const auto frames = feedAll(d, stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(std::get<WheelCommand>(frames[0].message).left_mm_s, 0);
  EXPECT_EQ(d.stats().crc_errors, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, bad.size());
}

TEST(Decoder, OversizedLengthIsAFramingError) {
  const Bytes stream = cat({Bytes{0xAA, 0x55, 200, 0x01, 0x00}, encode(EStop{0}, 1)});
  FrameDecoder d;
  const auto frames = feedAll(d, stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(d.stats().length_errors, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, 5u);
}

TEST(Encode, PayloadOverTheProtocolMaximumIsRefused) {
  EXPECT_EQ(encodeFrame(0x70, 0, Bytes(kMaxPayload, 1)).size(), kMaxPayload + 7);
  EXPECT_THROW(encodeFrame(0x70, 0, Bytes(kMaxPayload + 1, 1)), std::invalid_argument);
  EXPECT_THROW(encodeFrame(0x70, 0, Bytes(255, 1)), std::invalid_argument);
}

TEST(Decoder, UnknownTypeAndWrongPayloadSize) {
  const Bytes stream = cat({encodeFrame(0x70, 1, {1, 2, 3}), encodeFrame(msg::kWheelCommand, 2, {1, 2})});
  FrameDecoder d;
  const auto frames = feedAll(d, stream);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(frames[0].message));
  EXPECT_EQ(frames[0].payload, (Bytes{1, 2, 3}));
  EXPECT_TRUE(std::holds_alternative<std::monostate>(frames[1].message));
  EXPECT_EQ(d.stats().unknown_types, 1u);
  EXPECT_EQ(d.stats().payload_errors, 1u);
}

TEST(Decoder, SequenceGapsAreCountedWithWrap) {
  const Bytes stream = cat({encode(Heartbeat{}, 254), encode(Heartbeat{}, 255), encode(Heartbeat{}, 2)});
  FrameDecoder d;
  feedAll(d, stream);
  EXPECT_EQ(d.stats().seq_gaps, 2u);  // 0 and 1 missing
  d.resetStream();
  feedAll(d, encode(Heartbeat{}, 100));  // a new stream starts without a gap
  EXPECT_EQ(d.stats().seq_gaps, 2u);
}

TEST(Decoder, EmptyFeedIsHarmless) {
  FrameDecoder d;
  std::vector<Frame> out;
  d.feed(nullptr, 0, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(d.stats().bytes_in, 0u);
}
