#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "orchard_plugins/devices/rplidar_protocol.h"

using namespace orchard_plugins::rplidar;
using Bytes = std::vector<std::uint8_t>;

namespace {
// A plausible revolution: one sample per degree, distances 1.000 m + 1 mm per degree.
std::vector<ScanSample> revolution(int n = 360) {
  std::vector<ScanSample> s(n);
  for (int i = 0; i < n; ++i) {
    s[i].angle_q6 = static_cast<std::uint16_t>(i * 64 * 360 / n);
    s[i].distance_q2 = static_cast<std::uint16_t>((1000 + i) * 4);
    s[i].quality = 47;
    s[i].start = i == 0 ? 1 : 0;
  }
  return s;
}
Bytes encodeAll(const std::vector<ScanSample>& s) {
  Bytes out;
  for (const auto& x : s) encodeSample(x, out);
  return out;
}
bool same(const ScanSample& a, const ScanSample& b) {
  return a.angle_q6 == b.angle_q6 && a.distance_q2 == b.distance_q2 && a.quality == b.quality &&
         a.start == b.start;
}
DecodeOutput scanDecode(Decoder& d, const Bytes& b) {
  DecodeOutput out;
  const Bytes desc = encodeDescriptor(*knownDescriptor(resp::kScan));
  d.feed(desc.data(), desc.size(), out);
  d.feed(b.data(), b.size(), out);
  return out;
}
}  // namespace

TEST(Request, PlainAndWithPayload) {
  EXPECT_EQ(encodeRequest(cmd::kScan), (Bytes{0xA5, 0x20}));
  EXPECT_EQ(encodeRequest(cmd::kStop), (Bytes{0xA5, 0x25}));
  EXPECT_EQ(encodeRequest(cmd::kGetHealth), (Bytes{0xA5, 0x52}));
  // EXPRESS_SCAN with 5 zero bytes: checksum 0xA5 ^ 0x82 ^ 0x05 = 0x22.
  EXPECT_EQ(encodeRequest(cmd::kExpressScan, {0, 0, 0, 0, 0}),
            (Bytes{0xA5, 0x82, 0x05, 0, 0, 0, 0, 0, 0x22}));
}

TEST(Descriptor, KnownBytes) {
  EXPECT_EQ(encodeDescriptor(*knownDescriptor(resp::kScan)), (Bytes{0xA5, 0x5A, 0x05, 0x00, 0x00, 0x40, 0x81}));
  EXPECT_EQ(encodeDescriptor(*knownDescriptor(resp::kInfo)), (Bytes{0xA5, 0x5A, 0x14, 0x00, 0x00, 0x00, 0x04}));
  EXPECT_EQ(encodeDescriptor(*knownDescriptor(resp::kHealth)), (Bytes{0xA5, 0x5A, 0x03, 0x00, 0x00, 0x00, 0x06}));
  EXPECT_FALSE(knownDescriptor(0x33).has_value());
}

TEST(Sample, BitLayout) {
  // quality 15, start, 90 deg = 5760 q6 = 0x1680, 1000 mm = 4000 q2 = 0x0FA0.
  ScanSample s;
  s.quality = 15;
  s.start = 1;
  s.angle_q6 = 5760;
  s.distance_q2 = 4000;
  Bytes b;
  encodeSample(s, b);
  EXPECT_EQ(b, (Bytes{0x3D, 0x01, 0x2D, 0xA0, 0x0F}));
  EXPECT_TRUE(sampleLooksValid(b.data()));
  EXPECT_TRUE(same(decodeSample(b.data()), s));
  s.start = 0;
  b.clear();
  encodeSample(s, b);
  EXPECT_EQ(b[0], 0x3E);  // !S set
}

TEST(Sample, ChecksRejectBadBits) {
  Bytes good{0x3D, 0x01, 0x2D, 0xA0, 0x0F};
  Bytes b = good;
  b[0] = 0x3F;  // S == !S
  EXPECT_FALSE(sampleLooksValid(b.data()));
  b = good;
  b[1] = 0x00;  // C == 0
  EXPECT_FALSE(sampleLooksValid(b.data()));
  b = good;
  b[2] = 0xB4;  // angle_q6 = 0xB4 << 7 = 23040 = 360 deg
  EXPECT_FALSE(sampleLooksValid(b.data()));
}

TEST(Decoder, CleanStreamHoldsBackOneSample) {
  const auto rev = revolution();
  Decoder d;
  const auto out = scanDecode(d, encodeAll(rev));
  ASSERT_EQ(out.descriptors.size(), 1u);
  EXPECT_TRUE(d.inScanStream());
  ASSERT_EQ(out.samples.size(), rev.size() - 1);  // the last waits for its successor
  for (std::size_t i = 0; i + 1 < rev.size(); ++i) EXPECT_TRUE(same(out.samples[i], rev[i])) << i;
  EXPECT_EQ(d.pending(), 5u);
  EXPECT_EQ(d.stats().bytes_dropped, 0u);
  EXPECT_EQ(d.stats().check_failures, 0u);
}

TEST(Decoder, GarbageCostsAtMostTheBrokenSample) {
  const auto rev = revolution();
  Bytes b = encodeAll(rev);
  const Bytes garbage{0x00, 0xFF, 0x13, 0x37, 0x00, 0x00, 0xFF};
  b.insert(b.begin() + 100 * 5 + 2, garbage.begin(), garbage.end());  // inside sample 100
  Decoder d;
  const auto out = scanDecode(d, b);
  // Sample 100 is split by the garbage and lost; every other one (but the held-back last) is out.
  ASSERT_EQ(out.samples.size(), rev.size() - 2);
  for (std::size_t i = 0; i < 100; ++i) EXPECT_TRUE(same(out.samples[i], rev[i])) << i;
  for (std::size_t i = 101; i + 1 < rev.size(); ++i) EXPECT_TRUE(same(out.samples[i - 1], rev[i])) << i;
  EXPECT_EQ(d.stats().check_failures, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, 5u + garbage.size());
}

TEST(Decoder, LostByteCostsOneSample) {
  const auto rev = revolution();
  Bytes b = encodeAll(rev);
  b.erase(b.begin() + 200 * 5 + 3);  // a distance byte of sample 200
  Decoder d;
  const auto out = scanDecode(d, b);
  ASSERT_EQ(out.samples.size(), rev.size() - 2);
  for (std::size_t i = 0; i < 200; ++i) EXPECT_TRUE(same(out.samples[i], rev[i])) << i;
  for (std::size_t i = 201; i + 1 < rev.size(); ++i) EXPECT_TRUE(same(out.samples[i - 1], rev[i])) << i;
  EXPECT_EQ(d.stats().check_failures, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, 4u);
}

TEST(Decoder, FailedCheckBitCostsOneSample) {
  const auto rev = revolution();
  Bytes b = encodeAll(rev);
  b[50 * 5 + 1] &= 0xFE;  // C bit of sample 50 cleared
  Decoder d;
  const auto out = scanDecode(d, b);
  ASSERT_EQ(out.samples.size(), rev.size() - 2);
  for (std::size_t i = 0; i < 50; ++i) EXPECT_TRUE(same(out.samples[i], rev[i])) << i;
  for (std::size_t i = 51; i + 1 < rev.size(); ++i) EXPECT_TRUE(same(out.samples[i - 1], rev[i])) << i;
  // Sample 49's look-ahead (50) fails, but 51 and 52 are aligned: only 50 is dropped.
  EXPECT_EQ(d.stats().check_failures, 1u);
  EXPECT_EQ(d.stats().bytes_dropped, 5u);
}

TEST(Decoder, SplitFeedsGiveTheSameSamples) {
  const auto rev = revolution(50);
  const Bytes b = encodeAll(rev);
  Decoder whole, split;
  const auto a = scanDecode(whole, b);
  DecodeOutput out;
  const Bytes desc = encodeDescriptor(*knownDescriptor(resp::kScan));
  for (std::uint8_t x : desc) split.feed(&x, 1, out);
  for (std::size_t i = 0; i < b.size(); i += 3) split.feed(b.data() + i, std::min<std::size_t>(3, b.size() - i), out);
  ASSERT_EQ(a.samples.size(), out.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) EXPECT_TRUE(same(a.samples[i], out.samples[i]));
}

TEST(Decoder, HealthAndInfoAfterGarbage) {
  DeviceInfo info;
  info.model = 0x18;
  info.firmware_minor = 29;
  info.firmware_major = 1;
  info.hardware = 7;
  for (int i = 0; i < 16; ++i) info.serial[i] = static_cast<std::uint8_t>(i * 17);
  Bytes b{0x01, 0xA5, 0x02};  // garbage with a false sync byte
  for (auto x : encodeDescriptor(*knownDescriptor(resp::kHealth))) b.push_back(x);
  for (auto x : encodeHealth(DeviceHealth{HealthStatus::kWarning, 0x1234})) b.push_back(x);
  for (auto x : encodeDescriptor(*knownDescriptor(resp::kInfo))) b.push_back(x);
  for (auto x : encodeInfo(info)) b.push_back(x);
  Decoder d;
  DecodeOutput out;
  d.feed(b.data(), b.size(), out);
  ASSERT_EQ(out.responses.size(), 2u);
  EXPECT_EQ(out.responses[0].type, resp::kHealth);
  const auto h = parseHealth(out.responses[0].payload.data(), out.responses[0].payload.size());
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->status, HealthStatus::kWarning);
  EXPECT_EQ(h->error_code, 0x1234);
  const auto i2 = parseInfo(out.responses[1].payload.data(), out.responses[1].payload.size());
  ASSERT_TRUE(i2.has_value());
  EXPECT_EQ(i2->model, 0x18);
  EXPECT_EQ(i2->firmware_major, 1);
  EXPECT_EQ(i2->firmware_minor, 29);
  EXPECT_EQ(i2->hardware, 7);
  EXPECT_EQ(i2->serialHex(), "00112233445566778899AABBCCDDEEFF");
  EXPECT_EQ(d.stats().bytes_dropped, 3u);
  EXPECT_FALSE(d.inScanStream());
}

TEST(Decoder, PayloadParsersRejectWrongSizes) {
  const Bytes three{0, 0, 0};
  EXPECT_FALSE(parseInfo(three.data(), 3).has_value());
  EXPECT_FALSE(parseHealth(three.data(), 2).has_value());
  const Bytes bad_status{3, 0, 0};
  EXPECT_FALSE(parseHealth(bad_status.data(), 3).has_value());
  const auto r = parseSampleRate(encodeSampleRate(SampleRate{500, 125}).data(), 4);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->standard_us, 500);
  EXPECT_EQ(r->express_us, 125);
}

TEST(Decoder, NewDescriptorInsideScanStream) {
  const auto rev = revolution(20);
  Bytes b = encodeAll(rev);
  for (auto x : encodeDescriptor(*knownDescriptor(resp::kHealth))) b.push_back(x);
  for (auto x : encodeHealth(DeviceHealth{})) b.push_back(x);
  Decoder d;
  const auto out = scanDecode(d, b);
  EXPECT_EQ(out.samples.size(), rev.size());  // the last sample is released by the descriptor
  ASSERT_EQ(out.responses.size(), 1u);
  EXPECT_EQ(out.responses[0].type, resp::kHealth);
  EXPECT_EQ(d.stats().check_failures, 0u);
}

TEST(Decoder, UnknownDescriptorTypeIsSkippedWhenTooLarge) {
  Bytes b{0xA5, 0x5A, 0x00, 0x10, 0x00, 0x00, 0x77};  // single, 4096 bytes: refused
  for (auto x : encodeDescriptor(*knownDescriptor(resp::kHealth))) b.push_back(x);
  for (auto x : encodeHealth(DeviceHealth{HealthStatus::kError, 7})) b.push_back(x);
  Decoder d;
  DecodeOutput out;
  d.feed(b.data(), b.size(), out);
  ASSERT_EQ(out.responses.size(), 1u);
  EXPECT_EQ(d.stats().unknown_descriptors, 1u);
}

TEST(RequestDecoder, DecodesAndChecks) {
  Bytes b{0x00};
  for (auto x : encodeRequest(cmd::kGetHealth)) b.push_back(x);
  Bytes bad = encodeRequest(cmd::kExpressScan, {0, 0, 0, 0, 0});
  bad.back() ^= 0xFF;
  b.insert(b.end(), bad.begin(), bad.end());
  for (auto x : encodeRequest(cmd::kScan)) b.push_back(x);
  RequestDecoder d;
  std::vector<Request> out;
  d.feed(b.data(), b.size(), out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].command, cmd::kGetHealth);
  EXPECT_EQ(out[1].command, cmd::kScan);
  EXPECT_EQ(d.stats().checksum_errors, 1u);
}

TEST(BuildScan, AngleCompensateFollowsRplidarRos) {
  const auto rev = revolution();
  ScanBuildParams p;
  const LaserScanData s = buildScan(rev, p);
  ASSERT_EQ(s.status, ScanStatus::kOk);
  ASSERT_EQ(s.ranges.size(), 360u);
  EXPECT_NEAR(s.angle_increment, M_PI / 180, 1e-12);
  EXPECT_NEAR(s.angle_max, M_PI, 1e-12);
  EXPECT_NEAR(s.angle_min, M_PI - 359 * M_PI / 180, 1e-12);
  // Device angle i deg -> ROS angle pi - i deg -> index 359 - i.
  EXPECT_FLOAT_EQ(s.ranges[359], 1.000f);
  EXPECT_FLOAT_EQ(s.ranges[359 - 90], 1.090f);
  EXPECT_FLOAT_EQ(s.intensities[0], 47.0f);
  EXPECT_EQ(s.samples_valid, 360u);
}

TEST(BuildScan, InvertedAndEmptyBins) {
  auto rev = revolution();
  rev[10].distance_q2 = 0;  // no return at 10 deg
  ScanBuildParams p;
  p.inverted = true;
  const LaserScanData s = buildScan(rev, p);
  EXPECT_NEAR(s.angle_min, -M_PI, 1e-12);
  EXPECT_FLOAT_EQ(s.ranges[0], 1.000f);
  EXPECT_TRUE(std::isinf(s.ranges[10]));
  EXPECT_FLOAT_EQ(s.ranges[11], 1.011f);
}

TEST(BuildScan, RawModeSpansValidSamples) {
  auto rev = revolution(4);  // 0, 90, 180, 270 deg
  rev[0].distance_q2 = 0;
  ScanBuildParams p;
  p.angle_compensate = false;
  const LaserScanData s = buildScan(rev, p);
  ASSERT_EQ(s.status, ScanStatus::kOk);
  ASSERT_EQ(s.ranges.size(), 3u);  // from 90 to 270 deg
  EXPECT_NEAR(s.angle_increment, M_PI / 2, 1e-12);
  EXPECT_NEAR(s.angle_min, M_PI - 1.5 * M_PI, 1e-12);
  EXPECT_NEAR(s.angle_max, M_PI - 0.5 * M_PI, 1e-12);
  EXPECT_FLOAT_EQ(s.ranges[0], (1000 + 3) / 1000.0f);  // reversed: 270 deg first
}

TEST(BuildScan, TooFewSamplesAndBadParams) {
  std::vector<ScanSample> one(1);
  EXPECT_EQ(buildScan(one, ScanBuildParams{}).status, ScanStatus::kTooFewSamples);
  ScanBuildParams p;
  p.range_max = 0.1;
  EXPECT_THROW(buildScan(revolution(), p), std::invalid_argument);
  p = ScanBuildParams{};
  p.angle_compensate_multiple = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}
