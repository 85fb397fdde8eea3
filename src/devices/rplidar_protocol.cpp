// RPLIDAR A1 codec: see rplidar_protocol.h for the byte layouts.
#include "orchard_plugins/devices/rplidar_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace orchard_plugins {
namespace rplidar {

namespace {
constexpr double kPi = 3.141592653589793;
constexpr double kDegToRad = kPi / 180.0;

std::uint16_t le16(const std::uint8_t* b) {
  return static_cast<std::uint16_t>(b[0] | (static_cast<std::uint16_t>(b[1]) << 8));
}
std::uint32_t le32(const std::uint8_t* b) {
  return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
         (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
}
void putLe16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
}  // namespace

std::optional<Descriptor> knownDescriptor(std::uint8_t type) {
  switch (type) {
    case resp::kScan: return Descriptor{5, SendMode::kMultiple, type};
    case resp::kExpressScan: return Descriptor{84, SendMode::kMultiple, type};
    case resp::kInfo: return Descriptor{20, SendMode::kSingle, type};
    case resp::kHealth: return Descriptor{3, SendMode::kSingle, type};
    case resp::kSampleRate: return Descriptor{4, SendMode::kSingle, type};
    default: return std::nullopt;
  }
}

std::vector<std::uint8_t> expressScanPayload() { return std::vector<std::uint8_t>(5, 0); }

bool DeviceInfo::supportsExpressScan() const {
  return firmware_major > kExpressMinFirmwareMajor ||
         (firmware_major == kExpressMinFirmwareMajor && firmware_minor >= kExpressMinFirmwareMinor);
}

std::string DeviceInfo::serialHex() const {
  std::string s;
  char buf[3];
  for (std::uint8_t b : serial) {
    std::snprintf(buf, sizeof(buf), "%02X", b);
    s += buf;
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Encoders

std::vector<std::uint8_t> encodeRequest(std::uint8_t command, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> out{kRequestStart, command};
  if (payload.empty()) return out;
  if (payload.size() > 255) throw std::invalid_argument("rplidar request payload longer than 255 bytes");
  out.push_back(static_cast<std::uint8_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  std::uint8_t checksum = 0;
  for (std::uint8_t b : out) checksum ^= b;
  out.push_back(checksum);
  return out;
}

std::vector<std::uint8_t> encodeDescriptor(const Descriptor& d) {
  const std::uint32_t word =
      (d.length & 0x3FFFFFFFu) | (static_cast<std::uint32_t>(d.mode) << 30);
  return {kDescriptorSync1,
          kDescriptorSync2,
          static_cast<std::uint8_t>(word & 0xFF),
          static_cast<std::uint8_t>((word >> 8) & 0xFF),
          static_cast<std::uint8_t>((word >> 16) & 0xFF),
          static_cast<std::uint8_t>((word >> 24) & 0xFF),
          d.type};
}

void encodeSample(const ScanSample& s, std::vector<std::uint8_t>& out) {
  const std::uint8_t start = s.start ? 1 : 0;
  const std::uint16_t angle = s.angle_q6 & 0x7FFF;
  out.push_back(static_cast<std::uint8_t>(((s.quality & 0x3F) << 2) | ((start ^ 1) << 1) | start));
  out.push_back(static_cast<std::uint8_t>(((angle & 0x7F) << 1) | 1));
  out.push_back(static_cast<std::uint8_t>(angle >> 7));
  putLe16(out, s.distance_q2);
}

std::vector<std::uint8_t> encodeInfo(const DeviceInfo& info) {
  std::vector<std::uint8_t> out(20);
  out[0] = info.model;
  out[1] = info.firmware_minor;
  out[2] = info.firmware_major;
  out[3] = info.hardware;
  std::copy(std::begin(info.serial), std::end(info.serial), out.begin() + 4);
  return out;
}

std::vector<std::uint8_t> encodeHealth(const DeviceHealth& health) {
  std::vector<std::uint8_t> out{static_cast<std::uint8_t>(health.status)};
  putLe16(out, health.error_code);
  return out;
}

std::vector<std::uint8_t> encodeSampleRate(const SampleRate& rate) {
  std::vector<std::uint8_t> out;
  putLe16(out, rate.standard_us);
  putLe16(out, rate.express_us);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Payload parsers

std::optional<DeviceInfo> parseInfo(const std::uint8_t* data, std::size_t size) {
  if (size != 20 || data == nullptr) return std::nullopt;
  DeviceInfo info;
  info.model = data[0];
  info.firmware_minor = data[1];
  info.firmware_major = data[2];
  info.hardware = data[3];
  std::copy(data + 4, data + 20, info.serial);
  return info;
}

std::optional<DeviceHealth> parseHealth(const std::uint8_t* data, std::size_t size) {
  if (size != 3 || data == nullptr || data[0] > 2) return std::nullopt;
  DeviceHealth h;
  h.status = static_cast<HealthStatus>(data[0]);
  h.error_code = le16(data + 1);
  return h;
}

std::optional<SampleRate> parseSampleRate(const std::uint8_t* data, std::size_t size) {
  if (size != 4 || data == nullptr) return std::nullopt;
  return SampleRate{le16(data), le16(data + 2)};
}

bool sampleLooksValid(const std::uint8_t* b) {
  const bool s = (b[0] & 0x01) != 0;
  const bool not_s = (b[0] & 0x02) != 0;
  if (s == not_s) return false;
  if ((b[1] & 0x01) == 0) return false;
  const std::uint16_t angle = static_cast<std::uint16_t>((b[1] >> 1) | (static_cast<std::uint16_t>(b[2]) << 7));
  return angle < kMaxAngleQ6;
}

ScanSample decodeSample(const std::uint8_t* b) {
  ScanSample s;
  s.start = b[0] & 0x01;
  s.quality = b[0] >> 2;
  s.angle_q6 = static_cast<std::uint16_t>((b[1] >> 1) | (static_cast<std::uint16_t>(b[2]) << 7));
  s.distance_q2 = le16(b + 3);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Decoder

void Decoder::feed(const std::uint8_t* data, std::size_t size, DecodeOutput& out) {
  if (data != nullptr && size > 0) {
    stats_.bytes_in += size;
    buffer_.insert(buffer_.end(), data, data + size);
  }
  process(out);
  compact();
  stats_.capsules_estimated = sequencer_.stats().capsules_estimated;
  stats_.capsules_dropped = sequencer_.stats().capsules_dropped;
}

void Decoder::resetStream() {
  buffer_.clear();
  head_ = 0;
  state_ = State::kSearch;
  in_sync_ = false;
  capsule_gap_ = 0;
  sequencer_.resetStream();
}

void Decoder::reset() {
  resetStream();
  sequencer_.reset();
  stats_ = DecoderStats{};
}

void Decoder::assumeScanStream() {
  state_ = State::kScan;
  current_ = *knownDescriptor(resp::kScan);
  in_sync_ = false;
}

void Decoder::dropBytes(std::size_t n) {
  head_ += n;
  stats_.bytes_dropped += n;
}

void Decoder::compact() {
  if (head_ == 0) return;
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(head_));
  head_ = 0;
}

bool Decoder::tryDescriptor(bool known_only, DecodeOutput& out) {
  const std::uint8_t* b = buffer_.data() + head_;
  const std::uint32_t word = le32(b + 2);
  Descriptor d;
  d.length = word & 0x3FFFFFFFu;
  const std::uint32_t mode = word >> 30;
  d.type = b[6];
  const std::optional<Descriptor> known = knownDescriptor(d.type);
  bool accept = false;
  if (mode <= 1) {
    d.mode = static_cast<SendMode>(mode);
    if (known) {
      accept = (*known == d);
    } else if (!known_only) {
      accept = (d.mode == SendMode::kSingle && d.length <= kMaxSingleResponse) ||
               (d.mode == SendMode::kMultiple && d.length > 0 && d.length <= kMaxSingleResponse);
    }
  }
  if (!accept) {
    if (!known_only) ++stats_.unknown_descriptors;
    return false;
  }
  head_ += kDescriptorSize;
  ++stats_.descriptors;
  out.descriptors.push_back(d);
  current_ = d;
  in_sync_ = false;
  if (state_ == State::kExpress) {
    // The express stream ends here: finish its held capsule, start the next stream afresh.
    const std::size_t before = out.samples.size();
    sequencer_.breakSequence(out.samples);
    stats_.samples += out.samples.size() - before;
    stats_.express_samples += out.samples.size() - before;
  }
  sequencer_.resetStream();
  if (d.mode == SendMode::kSingle) {
    state_ = State::kSingle;
  } else if (d.type == resp::kScan) {
    state_ = State::kScan;
  } else if (d.type == resp::kExpressScan) {
    state_ = State::kExpress;
    in_sync_ = true;  // the first capsule starts right after the descriptor
    capsule_gap_ = 0;
  } else {
    state_ = State::kOtherStream;
  }
  return true;
}

bool Decoder::processExpress(DecodeOutput& out) {
  const std::size_t avail = buffer_.size() - head_;
  const std::uint8_t* b = buffer_.data() + head_;
  // 0xA5 0x5A is also a possible capsule start (sync nibbles A and 5): only an exact known
  // descriptor ends the capsule stream.
  if (avail >= 2 && b[0] == kDescriptorSync1 && b[1] == kDescriptorSync2) {
    if (avail < kDescriptorSize) return false;
    if (tryDescriptor(true, out)) return true;
  }
  if (avail < kCapsuleSize) return false;
  const std::size_t before = out.samples.size();
  if (capsuleLooksValid(b)) {
    const ExpressCapsule c = decodeCapsule(b);
    head_ += kCapsuleSize;
    ++stats_.capsules;
    sequencer_.push(c, in_sync_ ? capsule_gap_ : -1, out.samples);
    in_sync_ = true;
    capsule_gap_ = 0;
  } else if (in_sync_) {
    // Look at the capsule slot after the broken one: valid -> only this capsule is corrupted.
    if (avail < 2 * kCapsuleSize) return false;
    ++stats_.capsule_failures;
    if (capsuleLooksValid(b + kCapsuleSize)) {
      dropBytes(kCapsuleSize);
      ++capsule_gap_;
    } else {
      sequencer_.breakSequence(out.samples);
      in_sync_ = false;
      dropBytes(1);
    }
  } else {
    dropBytes(1);
  }
  const std::size_t n = out.samples.size() - before;
  stats_.samples += n;
  stats_.express_samples += n;
  return true;
}

void Decoder::process(DecodeOutput& out) {
  for (;;) {
    const std::size_t avail = buffer_.size() - head_;
    const std::uint8_t* b = buffer_.data() + head_;
    switch (state_) {
      case State::kSearch:
      case State::kOtherStream: {
        // Skip to the next 0xA5 0x5A; a trailing 0xA5 is kept for the next feed.
        std::size_t i = 0;
        while (i + 1 < avail && !(b[i] == kDescriptorSync1 && b[i + 1] == kDescriptorSync2)) ++i;
        if (i + 1 >= avail && !(avail > 0 && b[avail - 1] == kDescriptorSync1)) i = avail;
        if (i > 0) {
          dropBytes(i);
          continue;
        }
        if (avail < kDescriptorSize) return;
        if (!tryDescriptor(state_ == State::kOtherStream, out)) dropBytes(1);
        continue;
      }
      case State::kSingle: {
        if (avail < current_.length) return;
        Response r;
        r.type = current_.type;
        r.payload.assign(b, b + current_.length);
        out.responses.push_back(std::move(r));
        head_ += current_.length;
        ++stats_.responses;
        state_ = State::kSearch;
        continue;
      }
      case State::kScan: {
        if (avail >= 2 && b[0] == kDescriptorSync1 && b[1] == kDescriptorSync2) {
          // Not a sample (C bit of 0x5A is 0): a new descriptor or garbage.
          if (avail < kDescriptorSize) return;
          if (tryDescriptor(true, out)) continue;
        }
        if (avail < kSampleSize) return;
        if (!sampleLooksValid(b)) {
          if (in_sync_) ++stats_.check_failures;
          in_sync_ = false;
          dropBytes(1);
          continue;
        }
        if (avail < 2 * kSampleSize) {
          // Look-ahead needs the next sample, unless a descriptor is starting right after.
          if (avail >= kSampleSize + 2 && b[5] == kDescriptorSync1 && b[6] == kDescriptorSync2) {
            // fall through to emit
          } else {
            return;
          }
        } else if (!sampleLooksValid(b + kSampleSize) &&
                   !(b[5] == kDescriptorSync1 && b[6] == kDescriptorSync2)) {
          if (in_sync_) {
            // The next sample is broken. If the two after it are aligned, only it is broken
            // (a corrupted byte): keep this sample and drop exactly the next one. Otherwise
            // bytes were lost or inserted, so this sample is suspect too: resynchronise.
            if (avail < 4 * kSampleSize) return;
            ++stats_.check_failures;
            if (sampleLooksValid(b + 2 * kSampleSize) && sampleLooksValid(b + 3 * kSampleSize)) {
              out.samples.push_back(decodeSample(b));
              ++stats_.samples;
              head_ += kSampleSize;
              dropBytes(kSampleSize);
              continue;
            }
          }
          in_sync_ = false;
          dropBytes(1);
          continue;
        }
        out.samples.push_back(decodeSample(b));
        ++stats_.samples;
        head_ += kSampleSize;
        in_sync_ = true;
        continue;
      }
      case State::kExpress:
        if (!processExpress(out)) return;
        continue;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// RequestDecoder

void RequestDecoder::feed(const std::uint8_t* data, std::size_t size, std::vector<Request>& out) {
  if (data != nullptr && size > 0) buffer_.insert(buffer_.end(), data, data + size);
  std::size_t head = 0;
  for (;;) {
    const std::size_t avail = buffer_.size() - head;
    const std::uint8_t* b = buffer_.data() + head;
    if (avail == 0) break;
    if (b[0] != kRequestStart) {
      ++head;
      ++stats_.bytes_dropped;
      continue;
    }
    if (avail < 2) break;
    const std::uint8_t command = b[1];
    if ((command & 0x80) == 0) {
      out.push_back(Request{command, {}});
      ++stats_.requests;
      head += 2;
      continue;
    }
    if (avail < 3) break;
    const std::size_t n = b[2];
    if (avail < 4 + n) break;
    std::uint8_t checksum = 0;
    for (std::size_t i = 0; i < 3 + n; ++i) checksum ^= b[i];
    if (checksum != b[3 + n]) {
      ++stats_.checksum_errors;
      ++head;
      continue;
    }
    out.push_back(Request{command, std::vector<std::uint8_t>(b + 3, b + 3 + n)});
    ++stats_.requests;
    head += 4 + n;
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(head));
}

// ---------------------------------------------------------------------------------------------
// Scan assembly

void ScanBuildParams::validate() const {
  if (angle_compensate_multiple < 1 || angle_compensate_multiple > 64)
    throw std::invalid_argument("angle_compensate_multiple must be in 1..64");
  if (!std::isfinite(range_min) || range_min < 0.0)
    throw std::invalid_argument("range_min must be finite and >= 0");
  if (!std::isfinite(range_max) || range_max <= range_min)
    throw std::invalid_argument("range_max must be finite and > range_min");
}

LaserScanData buildScan(const std::vector<ScanSample>& samples, const ScanBuildParams& params) {
  return buildScan(samples.data(), samples.size(), params);
}

LaserScanData buildScan(const ScanSample* samples, std::size_t count, const ScanBuildParams& params) {
  params.validate();
  LaserScanData scan;
  scan.samples_in = count;
  const float inf = std::numeric_limits<float>::infinity();
  std::size_t first = count, last = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (samples[i].distance_q2 == 0) continue;
    ++scan.samples_valid;
    if (first == count) first = i;
    last = i;
  }
  if (count < 2 || scan.samples_valid < 2) {
    scan.status = ScanStatus::kTooFewSamples;
    scan.reason = "a revolution needs at least two samples with a return";
    return scan;
  }
  // Device angles t (clockwise, degrees) become ROS angles pi - t (upright) or t - pi (inverted).
  std::vector<float> dev_ranges, dev_intens;  // in increasing device angle order
  double dev_first = 0.0, dev_step = 0.0;     // [rad] device angle of element 0, spacing
  if (params.angle_compensate) {
    const int m = params.angle_compensate_multiple;
    const std::size_t n = static_cast<std::size_t>(360 * m);
    dev_ranges.assign(n, inf);
    dev_intens.assign(n, 0.0f);
    for (std::size_t i = 0; i < count; ++i) {
      const ScanSample& s = samples[i];
      if (s.distance_q2 == 0) continue;
      std::size_t bin = static_cast<std::size_t>(s.angle_q6) * static_cast<std::size_t>(m) / 64u;
      if (bin >= n) bin = n - 1;
      const float r = static_cast<float>(s.distance_q2) / 4000.0f;
      if (r < dev_ranges[bin]) {  // several samples in one bin: keep the nearest return
        dev_ranges[bin] = r;
        dev_intens[bin] = static_cast<float>(s.quality);
      }
    }
    dev_first = 0.0;
    dev_step = kDegToRad / m;
  } else {
    const std::size_t n = last - first + 1;
    dev_ranges.resize(n);
    dev_intens.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const ScanSample& s = samples[first + i];
      dev_ranges[i] = s.distance_q2 == 0 ? inf : static_cast<float>(s.distance_q2) / 4000.0f;
      dev_intens[i] = static_cast<float>(s.quality);
    }
    const double a0 = samples[first].angle_q6 / 64.0 * kDegToRad;
    const double a1 = samples[last].angle_q6 / 64.0 * kDegToRad;
    if (!(a1 > a0)) {
      scan.status = ScanStatus::kBadAngles;
      scan.reason = "the last valid sample's angle is not above the first one's";
      return scan;
    }
    dev_first = a0;
    dev_step = (a1 - a0) / static_cast<double>(n - 1);
  }
  const std::size_t n = dev_ranges.size();
  const double dev_last = dev_first + dev_step * static_cast<double>(n - 1);
  scan.angle_increment = dev_step;
  if (!params.inverted) {
    // ROS angle decreases as the device angle grows: reverse the order.
    scan.angle_min = kPi - dev_last;
    scan.angle_max = kPi - dev_first;
    scan.ranges.assign(dev_ranges.rbegin(), dev_ranges.rend());
    scan.intensities.assign(dev_intens.rbegin(), dev_intens.rend());
  } else {
    scan.angle_min = dev_first - kPi;
    scan.angle_max = dev_last - kPi;
    scan.ranges = std::move(dev_ranges);
    scan.intensities = std::move(dev_intens);
  }
  return scan;
}

}  // namespace rplidar
}  // namespace orchard_plugins
