// Legacy EXPRESS_SCAN capsules: exact bytes, interpolation, checksum failures and resync.
#include <gtest/gtest.h>

#include <vector>

#include "orchard_plugins/devices/rplidar_express.h"
#include "orchard_plugins/devices/rplidar_protocol.h"

using namespace orchard_plugins::rplidar;
using Bytes = std::vector<std::uint8_t>;

namespace {
// 90 deg with S set; cabin 0: 1000 mm with dtheta +1 deg (+8 q3), 2000 mm with dtheta -1 deg
// (-8 q3 = 0b111000); the other cabins empty.
//   start word 0x8000 | 5760 = 0x9680                  -> 0x80 0x96
//   distance1 word 1000 << 2 | (8 >> 4) = 0x0FA0        -> 0xA0 0x0F
//   distance2 word 2000 << 2 | (56 >> 4) = 0x1F43       -> 0x43 0x1F
//   offsets (8 & 0xF) | (56 & 0xF) << 4 = 0x88
//   checksum 0x80 ^ 0x96 ^ 0xA0 ^ 0x0F ^ 0x43 ^ 0x1F ^ 0x88 = 0x6D -> 0xAD 0x56
Bytes knownCapsuleBytes() {
  Bytes b(kCapsuleSize, 0);
  const std::uint8_t head[] = {0xAD, 0x56, 0x80, 0x96, 0xA0, 0x0F, 0x43, 0x1F, 0x88};
  std::copy(std::begin(head), std::end(head), b.begin());
  return b;
}

ExpressCapsule capsuleAt(std::uint16_t angle_q6, bool start = false, std::uint16_t base_mm = 1000) {
  ExpressCapsule c;
  c.start_angle_q6 = angle_q6;
  c.start = start;
  for (std::size_t k = 0; k < kSamplesPerCapsule; ++k) {
    c.distance_mm[k] = static_cast<std::uint16_t>(base_mm + k);
    c.dtheta_q3[k] = static_cast<std::int8_t>(static_cast<int>(k % 7) - 3);  // -3..3
  }
  return c;
}

// n capsules 10 deg apart from `first_q6` (the first with S set), as the device sends them.
std::vector<ExpressCapsule> capsuleRun(int n, std::uint16_t first_q6 = 0) {
  std::vector<ExpressCapsule> v;
  for (int i = 0; i < n; ++i)
    v.push_back(capsuleAt(static_cast<std::uint16_t>((first_q6 + 640 * i) % 23040), i == 0,
                          static_cast<std::uint16_t>(1000 + 100 * i)));
  return v;
}

Bytes expressDescriptor() { return encodeDescriptor(*knownDescriptor(resp::kExpressScan)); }

std::vector<Bytes> encodeEach(const std::vector<ExpressCapsule>& caps) {
  std::vector<Bytes> out;
  for (const auto& c : caps) {
    Bytes b;
    encodeCapsule(c, b);
    out.push_back(b);
  }
  return out;
}

DecodeOutput decodeStream(Decoder& d, const std::vector<Bytes>& parts) {
  Bytes all = expressDescriptor();
  for (const auto& p : parts) all.insert(all.end(), p.begin(), p.end());
  DecodeOutput out;
  d.feed(all.data(), all.size(), out);
  return out;
}

// The samples capsule `c` must give with a span of `span_q6` (the formula of the header).
void expectExpanded(const ExpressCapsule& c, int span_q6, const ScanSample* got) {
  for (std::size_t k = 0; k < kSamplesPerCapsule; ++k) {
    const long raw32 = 32L * c.start_angle_q6 + static_cast<long>(span_q6) * static_cast<long>(k) -
                       256L * c.dtheta_q3[k];
    long q6 = ((raw32 + 16) % (23040L * 32) + 23040L * 32) % (23040L * 32) / 32;
    EXPECT_EQ(got[k].angle_q6, q6) << "k=" << k;
    EXPECT_EQ(got[k].distance_q2, c.distance_mm[k] * 4) << "k=" << k;
  }
}
}  // namespace

TEST(ExpressRequest, PayloadAndFirmwareRule) {
  EXPECT_EQ(encodeRequest(cmd::kExpressScan, expressScanPayload()),
            (Bytes{0xA5, 0x82, 0x05, 0, 0, 0, 0, 0, 0x22}));
  EXPECT_EQ(encodeDescriptor(*knownDescriptor(resp::kExpressScan)),
            (Bytes{0xA5, 0x5A, 0x54, 0x00, 0x00, 0x40, 0x82}));
  DeviceInfo info;
  info.firmware_major = 1;
  info.firmware_minor = 16;
  EXPECT_FALSE(info.supportsExpressScan());
  info.firmware_minor = 17;
  EXPECT_TRUE(info.supportsExpressScan());
  info.firmware_major = 2;
  info.firmware_minor = 0;
  EXPECT_TRUE(info.supportsExpressScan());
}

TEST(Capsule, KnownBytesDecodeAndEncode) {
  const Bytes b = knownCapsuleBytes();
  ASSERT_TRUE(capsuleLooksValid(b.data()));
  const ExpressCapsule c = decodeCapsule(b.data());
  EXPECT_EQ(c.start_angle_q6, 5760);
  EXPECT_TRUE(c.start);
  EXPECT_EQ(c.distance_mm[0], 1000);
  EXPECT_EQ(c.distance_mm[1], 2000);
  EXPECT_EQ(c.dtheta_q3[0], 8);
  EXPECT_EQ(c.dtheta_q3[1], -8);
  for (std::size_t k = 2; k < kSamplesPerCapsule; ++k) {
    EXPECT_EQ(c.distance_mm[k], 0);
    EXPECT_EQ(c.dtheta_q3[k], 0);
  }
  Bytes again;
  encodeCapsule(c, again);
  EXPECT_EQ(again, b);
}

TEST(Capsule, ChecksRejectBrokenBytes) {
  Bytes b = knownCapsuleBytes();
  b[40] ^= 0x01;  // payload bit flipped: checksum mismatch
  EXPECT_FALSE(capsuleLooksValid(b.data()));
  b = knownCapsuleBytes();
  b[0] = 0xBD;  // sync1 nibble 0xB
  EXPECT_FALSE(capsuleLooksValid(b.data()));
  b = knownCapsuleBytes();
  b[1] = 0x66;  // sync2 nibble 0x6
  EXPECT_FALSE(capsuleLooksValid(b.data()));
  ExpressCapsule c;
  c.start_angle_q6 = 23040;  // 360 deg: not a valid start angle (checksum still right)
  Bytes e;
  encodeCapsule(c, e);
  EXPECT_FALSE(capsuleLooksValid(e.data()));
}

TEST(Capsule, EncoderClipsFields) {
  ExpressCapsule c;
  c.distance_mm[0] = 20000;  // > 14 bits
  c.dtheta_q3[1] = 40;       // > 31
  c.dtheta_q3[2] = -40;      // < -32
  Bytes b;
  encodeCapsule(c, b);
  const ExpressCapsule d = decodeCapsule(b.data());
  EXPECT_EQ(d.distance_mm[0], kCapsuleMaxDistanceMm);
  EXPECT_EQ(d.dtheta_q3[1], 31);
  EXPECT_EQ(d.dtheta_q3[2], -32);
}

TEST(Capsule, AngleDiff) {
  EXPECT_EQ(angleDiffQ6(5760, 6400), 640);
  EXPECT_EQ(angleDiffQ6(22720, 320), 640);  // across 0 deg
  EXPECT_EQ(angleDiffQ6(100, 100), 0);
}

TEST(ExpressDecoder, KnownCapsuleAnglesAndDistances) {
  // The known capsule at 90 deg, then one at 100 deg: span 10 deg = 640 q6, 20 q6 per sample.
  std::vector<Bytes> parts{knownCapsuleBytes()};
  parts.push_back(Bytes());
  encodeCapsule(capsuleAt(6400), parts.back());
  Decoder d;
  const DecodeOutput out = decodeStream(d, parts);
  EXPECT_TRUE(d.inExpressStream());
  ASSERT_EQ(out.samples.size(), kSamplesPerCapsule);  // the second capsule waits for a successor
  // sample 0: 90 deg + 0 - 1 deg = 89 deg = 5696 q6; sample 1: 90 deg + 0.3125 + 1 deg = 5844 q6
  EXPECT_EQ(out.samples[0].angle_q6, 5696);
  EXPECT_EQ(out.samples[0].distance_q2, 4000);
  EXPECT_EQ(out.samples[0].quality, kExpressQuality);
  EXPECT_EQ(out.samples[1].angle_q6, 5844);
  EXPECT_EQ(out.samples[1].distance_q2, 8000);
  EXPECT_EQ(out.samples[2].angle_q6, 5800);
  EXPECT_EQ(out.samples[2].distance_q2, 0);
  EXPECT_EQ(out.samples[2].quality, 0);
  EXPECT_EQ(out.samples[31].angle_q6, 5760 + 31 * 20);
  for (const auto& s : out.samples) EXPECT_EQ(s.start, 0);
  EXPECT_EQ(d.stats().capsules, 2u);
  EXPECT_EQ(d.stats().express_samples, 32u);
  EXPECT_EQ(d.stats().samples, 32u);
  EXPECT_EQ(d.stats().bytes_dropped, 0u);
}

TEST(ExpressDecoder, StartFlagWhereTheRawAngleWraps) {
  // 355 deg then 5 deg: span 640 q6; raw angle of sample k = 22720 + 20 k wraps at k = 16.
  ExpressCapsule a = capsuleAt(22720, true);
  a.dtheta_q3.fill(0);
  a.dtheta_q3[16] = 8;  // +1 deg: the first sample of the new scan is reported at 359 deg
  std::vector<ExpressCapsule> caps{a, capsuleAt(320)};
  Decoder d;
  const DecodeOutput out = decodeStream(d, encodeEach(caps));
  ASSERT_EQ(out.samples.size(), 32u);
  for (std::size_t k = 0; k < 32; ++k) EXPECT_EQ(out.samples[k].start, k == 16 ? 1 : 0) << k;
  EXPECT_EQ(out.samples[15].angle_q6, 23020);
  EXPECT_EQ(out.samples[16].angle_q6, 23040 - 64);  // 0 deg - 1 deg, wrapped
  EXPECT_EQ(out.samples[17].angle_q6, 20);
}

TEST(ExpressDecoder, CleanRunFollowsTheFormula) {
  const auto caps = capsuleRun(40, 20000);  // crosses 0 deg
  Decoder d;
  const DecodeOutput out = decodeStream(d, encodeEach(caps));
  ASSERT_EQ(out.samples.size(), 39u * 32u);
  for (std::size_t i = 0; i + 1 < caps.size(); ++i)
    expectExpanded(caps[i], angleDiffQ6(caps[i].start_angle_q6, caps[i + 1].start_angle_q6),
                   out.samples.data() + 32 * i);
  int starts = 0;
  for (const auto& s : out.samples) starts += s.start;
  EXPECT_EQ(starts, 1);  // 390 deg covered from 312.5 deg: one crossing of 0 deg
  EXPECT_EQ(d.stats().capsule_failures, 0u);
}

TEST(ExpressDecoder, ChecksumFailureDropsOnlyThatCapsule) {
  const auto caps = capsuleRun(5);
  auto parts = encodeEach(caps);
  parts[2][30] ^= 0x10;  // a distance bit of capsule 2
  Decoder d;
  const DecodeOutput out = decodeStream(d, parts);
  // 0, 1 (span across the gap halved), 3; capsule 4 is held back.
  ASSERT_EQ(out.samples.size(), 3u * 32u);
  expectExpanded(caps[0], 640, out.samples.data());
  expectExpanded(caps[1], angleDiffQ6(caps[1].start_angle_q6, caps[3].start_angle_q6) / 2, out.samples.data() + 32);
  expectExpanded(caps[3], 640, out.samples.data() + 64);
  EXPECT_EQ(d.stats().capsule_failures, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, 84u);
  EXPECT_EQ(d.stats().capsules, 4u);
}

TEST(ExpressDecoder, GarbageBetweenCapsulesCostsNoCapsule) {
  const auto caps = capsuleRun(5);
  auto parts = encodeEach(caps);
  const Bytes garbage{0x00, 0xA5, 0x5A, 0x13, 0xFF, 0xA0, 0x50};
  parts[2].insert(parts[2].begin(), garbage.begin(), garbage.end());
  Decoder d;
  const DecodeOutput out = decodeStream(d, parts);
  // Capsule 1 has no aligned successor: expanded with the last span (640); capsule 2 is found
  // again after the garbage and confirmed by capsule 3.
  ASSERT_EQ(out.samples.size(), 4u * 32u);
  for (int i = 0; i < 4; ++i) expectExpanded(caps[i], 640, out.samples.data() + 32 * i);
  EXPECT_EQ(d.stats().capsule_failures, 1u);
  EXPECT_EQ(d.stats().capsules_estimated, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, garbage.size());
}

TEST(ExpressDecoder, LostByteCostsOneCapsule) {
  const auto caps = capsuleRun(6);
  auto parts = encodeEach(caps);
  parts[2].erase(parts[2].begin() + 50);
  Decoder d;
  const DecodeOutput out = decodeStream(d, parts);
  ASSERT_EQ(out.samples.size(), 4u * 32u);  // 0, 1 (estimated), 3, 4; 2 lost, 5 held
  expectExpanded(caps[0], 640, out.samples.data());
  expectExpanded(caps[1], 640, out.samples.data() + 32);
  expectExpanded(caps[3], 640, out.samples.data() + 64);
  expectExpanded(caps[4], 640, out.samples.data() + 96);
  EXPECT_EQ(d.stats().capsule_failures, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, 83u);
}

TEST(ExpressDecoder, StartFlagMidStreamDropsTheCapsuleBefore) {
  auto caps = capsuleRun(5);
  caps[2].start = true;  // the device restarted its angle estimate
  Decoder d;
  const DecodeOutput out = decodeStream(d, encodeEach(caps));
  ASSERT_EQ(out.samples.size(), 3u * 32u);  // 0, 2, 3; 1 cannot be interpolated, 4 held
  expectExpanded(caps[0], 640, out.samples.data());
  expectExpanded(caps[2], 640, out.samples.data() + 32);
  EXPECT_EQ(d.stats().capsules_dropped, 1u);
}

TEST(ExpressDecoder, GarbageBeforeTheFirstCapsuleIsSkipped) {
  const auto caps = capsuleRun(3);
  auto parts = encodeEach(caps);
  Bytes all{0x11, 0x22};
  for (auto x : expressDescriptor()) all.push_back(x);
  all.insert(all.end(), {0xA1, 0x52, 0x00});  // garbage right after the descriptor
  for (const auto& p : parts) all.insert(all.end(), p.begin(), p.end());
  Decoder d;
  DecodeOutput out;
  for (std::size_t i = 0; i < all.size(); i += 13) d.feed(all.data() + i, std::min<std::size_t>(13, all.size() - i), out);
  ASSERT_EQ(out.samples.size(), 2u * 32u);
  expectExpanded(caps[0], 640, out.samples.data());
  expectExpanded(caps[1], 640, out.samples.data() + 32);
  EXPECT_EQ(d.stats().bytes_dropped, 5u);
}

TEST(ExpressDecoder, NewDescriptorEndsTheCapsuleStream) {
  const auto caps = capsuleRun(3);
  auto parts = encodeEach(caps);
  Bytes tail = encodeDescriptor(*knownDescriptor(resp::kHealth));
  for (auto x : encodeHealth(DeviceHealth{})) tail.push_back(x);
  parts.push_back(tail);
  Decoder d;
  const DecodeOutput out = decodeStream(d, parts);
  ASSERT_EQ(out.responses.size(), 1u);
  EXPECT_EQ(out.responses[0].type, resp::kHealth);
  EXPECT_EQ(out.samples.size(), 3u * 32u);  // the held capsule finished with the last span
  EXPECT_FALSE(d.inExpressStream());
}

TEST(ExpressDecoder, ResetStreamForgetsTheHeldCapsule) {
  const auto caps = capsuleRun(2);
  Decoder d;
  decodeStream(d, encodeEach(caps));
  d.resetStream();
  EXPECT_FALSE(d.inExpressStream());
  const DecodeOutput out = decodeStream(d, encodeEach(capsuleRun(2, 1000)));
  ASSERT_EQ(out.samples.size(), 32u);
  EXPECT_EQ(out.samples[0].distance_q2, 1000 * 4);
}
