// Bindings of the device codecs: _devices.rplidar (RPLIDAR A1), _devices.base (STM32 chassis) and
// the differential-drive helpers (_devices.wheel_speeds_from_twist,
// _devices.twist_from_wheel_speeds, _devices.integrate_arc, _devices.integrate_wheel_travel).
//
// Byte inputs take any contiguous 1-byte buffer (bytes, bytearray, memoryview, numpy uint8);
// byte outputs are `bytes`; scan samples are numpy structured arrays of dtype
// [('angle_q6', u2), ('distance_q2', u2), ('quality', u1), ('start', u1)].
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "../call_lock.h"  // shared with _core
#include "orchard_plugins/devices/base_protocol.h"
#include "orchard_plugins/devices/diff_drive.h"
#include "orchard_plugins/devices/rplidar_protocol.h"

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {

namespace {

struct ByteView {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// A contiguous 1-byte-per-item buffer, or ValueError.
ByteView byteView(const py::buffer& b, const char* what) {
  const py::buffer_info info = b.request();
  if (info.itemsize != 1)
    throw py::value_error(std::string(what) + ": expected a buffer of bytes (itemsize 1), got itemsize " +
                          std::to_string(info.itemsize));
  if (info.ndim > 1)
    throw py::value_error(std::string(what) + ": expected a 1-D buffer, got " + std::to_string(info.ndim) + "-D");
  if (info.ndim == 1 && info.shape[0] > 1 && info.strides[0] != 1)
    throw py::value_error(std::string(what) + ": buffer must be contiguous");
  ByteView v;
  v.data = static_cast<const std::uint8_t*>(info.ptr);
  v.size = static_cast<std::size_t>(info.size);
  return v;
}

py::bytes toBytes(const std::vector<std::uint8_t>& v) {
  return py::bytes(reinterpret_cast<const char*>(v.data()), v.size());
}

/// Move a vector into a numpy array without copying its elements.
template <typename T>
py::array_t<T> toArray(std::vector<T>&& v) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(heap->size())}, {static_cast<py::ssize_t>(sizeof(T))},
                        heap->data(), owner);
}

/// `a` as a C-contiguous array of T (cast like numpy's astype), or ValueError.
template <typename T>
py::array_t<T, py::array::c_style> ensureArray(const py::array& a, const char* name) {
  auto r = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!r) throw py::value_error(std::string(name) + ": cannot convert to " + std::string(py::str(py::dtype::of<T>())));
  return r;
}

/// A 1-D integer-typed array converted to T (values are range-checked by the caller's encoder
/// semantics: quality is masked to 6 bits, angle to 15 bits), or ValueError.
template <typename T>
py::array_t<T, py::array::c_style> intArray(const py::array& a, const char* name) {
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'b')
    throw py::value_error(std::string(name) + ": expected an integer or bool array, got dtype " +
                          std::string(py::str(a.dtype())));
  if (a.ndim() != 1) throw py::value_error(std::string(name) + ": expected a 1-D array");
  return ensureArray<T>(a, name);
}

/// An integer-typed array of shape (n, cols) converted to T, or ValueError.
template <typename T>
py::array_t<T, py::array::c_style> intMatrix(const py::array& a, const char* name, py::ssize_t cols) {
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + ": expected an integer array, got dtype " + std::string(py::str(a.dtype())));
  if (a.ndim() != 2 || a.shape(1) != cols)
    throw py::value_error(std::string(name) + ": expected shape (n, " + std::to_string(cols) + ")");
  return ensureArray<T>(a, name);
}

/// A 1-D C-contiguous array of ScanSample records, or ValueError.
std::pair<const rplidar::ScanSample*, std::size_t> sampleArray(const py::array& a) {
  if (!a.dtype().equal(py::dtype::of<rplidar::ScanSample>()))
    throw py::value_error("samples: expected the dtype of rplidar.SAMPLE_DTYPE, got " +
                          std::string(py::str(a.dtype())));
  if (a.ndim() != 1) throw py::value_error("samples: expected a 1-D array");
  if (!(a.flags() & py::array::c_style)) throw py::value_error("samples: array must be C-contiguous");
  return {static_cast<const rplidar::ScanSample*>(a.data()), static_cast<std::size_t>(a.size())};
}

template <typename Stats>
py::dict statsDict(const Stats& s);

template <>
py::dict statsDict(const rplidar::DecoderStats& s) {
  py::dict d;
  d["bytes_in"] = s.bytes_in;
  d["samples"] = s.samples;
  d["descriptors"] = s.descriptors;
  d["responses"] = s.responses;
  d["bytes_dropped"] = s.bytes_dropped;
  d["check_failures"] = s.check_failures;
  d["unknown_descriptors"] = s.unknown_descriptors;
  d["capsules"] = s.capsules;
  d["capsule_failures"] = s.capsule_failures;
  d["express_samples"] = s.express_samples;
  d["capsules_estimated"] = s.capsules_estimated;
  d["capsules_dropped"] = s.capsules_dropped;
  return d;
}

template <>
py::dict statsDict(const base::DecoderStats& s) {
  py::dict d;
  d["bytes_in"] = s.bytes_in;
  d["frames"] = s.frames;
  d["crc_errors"] = s.crc_errors;
  d["length_errors"] = s.length_errors;
  d["bytes_dropped"] = s.bytes_dropped;
  d["unknown_types"] = s.unknown_types;
  d["payload_errors"] = s.payload_errors;
  d["seq_gaps"] = s.seq_gaps;
  return d;
}

/// Python-side result of rplidar.Decoder.feed.
struct PyDecodeOutput {
  py::array samples;
  std::vector<rplidar::Response> responses;
  std::vector<rplidar::Descriptor> descriptors;
};

void defineRplidar(py::module& parent) {
  using namespace rplidar;
  PYBIND11_NUMPY_DTYPE(ScanSample, angle_q6, distance_q2, quality, start);
  py::module m = parent.def_submodule("rplidar", "RPLIDAR A1 serial protocol codec");

  m.attr("CMD_STOP") = cmd::kStop;
  m.attr("CMD_RESET") = cmd::kReset;
  m.attr("CMD_SCAN") = cmd::kScan;
  m.attr("CMD_FORCE_SCAN") = cmd::kForceScan;
  m.attr("CMD_EXPRESS_SCAN") = cmd::kExpressScan;
  m.attr("CMD_GET_INFO") = cmd::kGetInfo;
  m.attr("CMD_GET_HEALTH") = cmd::kGetHealth;
  m.attr("CMD_GET_SAMPLERATE") = cmd::kGetSampleRate;
  m.attr("RESP_SCAN") = resp::kScan;
  m.attr("RESP_EXPRESS_SCAN") = resp::kExpressScan;
  m.attr("RESP_INFO") = resp::kInfo;
  m.attr("RESP_HEALTH") = resp::kHealth;
  m.attr("RESP_SAMPLERATE") = resp::kSampleRate;
  m.attr("SAMPLE_SIZE") = kSampleSize;
  m.attr("DESCRIPTOR_SIZE") = kDescriptorSize;
  m.attr("SAMPLE_DTYPE") = py::dtype::of<ScanSample>();
  m.attr("CAPSULE_SIZE") = kCapsuleSize;
  m.attr("SAMPLES_PER_CAPSULE") = kSamplesPerCapsule;
  m.attr("EXPRESS_QUALITY") = kExpressQuality;
  m.attr("EXPRESS_MIN_FIRMWARE") = py::make_tuple(kExpressMinFirmwareMajor, kExpressMinFirmwareMinor);

  py::enum_<SendMode>(m, "SendMode").value("SINGLE", SendMode::kSingle).value("MULTIPLE", SendMode::kMultiple);
  py::enum_<HealthStatus>(m, "HealthStatus")
      .value("GOOD", HealthStatus::kGood)
      .value("WARNING", HealthStatus::kWarning)
      .value("ERROR", HealthStatus::kError);
  py::enum_<ScanStatus>(m, "ScanStatus")
      .value("OK", ScanStatus::kOk)
      .value("TOO_FEW_SAMPLES", ScanStatus::kTooFewSamples)
      .value("BAD_ANGLES", ScanStatus::kBadAngles);

  py::class_<Descriptor>(m, "Descriptor", "A response descriptor")
      .def(py::init([](std::uint32_t length, SendMode mode, std::uint8_t type) {
             return Descriptor{length, mode, type};
           }),
           py::arg("length"), py::arg("mode"), py::arg("type"))
      .def_readwrite("length", &Descriptor::length, "[bytes] response length")
      .def_readwrite("mode", &Descriptor::mode)
      .def_readwrite("type", &Descriptor::type)
      .def("__eq__", [](const Descriptor& a, const Descriptor& b) { return a == b; })
      .def("__repr__", [](const Descriptor& d) {
        return "Descriptor(length=" + std::to_string(d.length) + ", mode=" +
               std::to_string(static_cast<int>(d.mode)) + ", type=" + std::to_string(d.type) + ")";
      });
  m.def("known_descriptor", &knownDescriptor, py::arg("type"),
        "The descriptor the device sends for a data type, None when unknown");

  py::class_<DeviceInfo>(m, "DeviceInfo", "GET_INFO payload")
      .def(py::init<>())
      .def_readwrite("model", &DeviceInfo::model)
      .def_readwrite("firmware_minor", &DeviceInfo::firmware_minor)
      .def_readwrite("firmware_major", &DeviceInfo::firmware_major)
      .def_readwrite("hardware", &DeviceInfo::hardware)
      .def_property(
          "serial", [](const DeviceInfo& i) { return py::bytes(reinterpret_cast<const char*>(i.serial), 16); },
          [](DeviceInfo& i, const py::bytes& b) {
            const std::string s = b;
            if (s.size() != 16) throw py::value_error("serial: expected 16 bytes");
            std::memcpy(i.serial, s.data(), 16);
          })
      .def_property_readonly("serial_hex", &DeviceInfo::serialHex)
      .def_property_readonly("supports_express_scan", &DeviceInfo::supportsExpressScan,
                             "firmware >= 1.17: legacy EXPRESS_SCAN (the SDK's GET_INFO check)");
  py::class_<DeviceHealth>(m, "DeviceHealth", "GET_HEALTH payload")
      .def(py::init([](HealthStatus s, std::uint16_t e) { return DeviceHealth{s, e}; }),
           py::arg("status") = HealthStatus::kGood, py::arg("error_code") = 0)
      .def_readwrite("status", &DeviceHealth::status)
      .def_readwrite("error_code", &DeviceHealth::error_code);
  py::class_<SampleRate>(m, "SampleRate", "GET_SAMPLERATE payload")
      .def(py::init([](std::uint16_t s, std::uint16_t e) { return SampleRate{s, e}; }),
           py::arg("standard_us") = 0, py::arg("express_us") = 0)
      .def_readwrite("standard_us", &SampleRate::standard_us, "[us] per sample in SCAN")
      .def_readwrite("express_us", &SampleRate::express_us, "[us] per sample in EXPRESS_SCAN");

  m.def(
      "encode_request",
      [](std::uint8_t command, const py::buffer& payload) {
        const ByteView v = byteView(payload, "payload");
        return toBytes(encodeRequest(command, std::vector<std::uint8_t>(v.data, v.data + v.size)));
      },
      py::arg("command"), py::arg("payload") = py::bytes(), "0xA5 cmd [size payload checksum]");
  m.def(
      "encode_descriptor", [](const Descriptor& d) { return toBytes(encodeDescriptor(d)); }, py::arg("descriptor"));
  m.def(
      "encode_info", [](const DeviceInfo& i) { return toBytes(encodeInfo(i)); }, py::arg("info"));
  m.def(
      "encode_health", [](const DeviceHealth& h) { return toBytes(encodeHealth(h)); }, py::arg("health"));
  m.def(
      "encode_sample_rate", [](const SampleRate& r) { return toBytes(encodeSampleRate(r)); }, py::arg("rate"));
  m.def(
      "encode_samples",
      [](const py::array& angle_q6, const py::array& distance_q2, const py::array& quality, const py::array& start) {
        auto a = intArray<std::uint16_t>(angle_q6, "angle_q6");
        auto d = intArray<std::uint16_t>(distance_q2, "distance_q2");
        auto q = intArray<std::uint8_t>(quality, "quality");
        auto s = intArray<std::uint8_t>(start, "start");
        const py::ssize_t n = a.size();
        if (d.size() != n || q.size() != n || s.size() != n)
          throw py::value_error("encode_samples: the four arrays must have the same length");
        std::vector<std::uint8_t> out;
        out.reserve(static_cast<std::size_t>(n) * kSampleSize);
        const auto* pa = a.data();
        const auto* pd = d.data();
        const auto* pq = q.data();
        const auto* ps = s.data();
        for (py::ssize_t i = 0; i < n; ++i) {
          ScanSample x;
          x.angle_q6 = pa[i];
          x.distance_q2 = pd[i];
          x.quality = pq[i];
          x.start = ps[i] ? 1 : 0;
          encodeSample(x, out);
        }
        return toBytes(out);
      },
      py::arg("angle_q6"), py::arg("distance_q2"), py::arg("quality"), py::arg("start"),
      "Encode 5-byte scan samples from four equal-length integer arrays");
  m.def(
      "express_scan_payload", []() { return toBytes(expressScanPayload()); },
      "the 5-byte payload of a legacy EXPRESS_SCAN request (working mode 0)");
  m.def("angle_diff_q6", &angleDiffQ6, py::arg("a_q6"), py::arg("b_q6"),
        "AngleDiff of the express protocol [deg/64]: b - a, or 360 deg + b - a when a > b");

  py::class_<ExpressCapsule>(m, "ExpressCapsule", "one legacy express capsule (84 bytes, 32 samples)")
      .def(py::init<>())
      .def_readwrite("start_angle_q6", &ExpressCapsule::start_angle_q6, "[deg/64] omega")
      .def_readwrite("start", &ExpressCapsule::start, "S: first capsule of a new express scan")
      .def_property_readonly(
          "distance_mm",
          [](const ExpressCapsule& c) {
            return toArray(std::vector<std::uint16_t>(c.distance_mm.begin(), c.distance_mm.end()));
          },
          "[mm] 32 distances in time order (a copy)")
      .def_property_readonly(
          "dtheta_q3",
          [](const ExpressCapsule& c) {
            return toArray(std::vector<std::int8_t>(c.dtheta_q3.begin(), c.dtheta_q3.end()));
          },
          "[deg/8] 32 signed angle compensations (a copy)");
  m.def(
      "capsule_looks_valid",
      [](const py::buffer& b) {
        const ByteView v = byteView(b, "capsule");
        return v.size == kCapsuleSize && capsuleLooksValid(v.data);
      },
      py::arg("capsule"), "84 bytes with sync nibbles 0xA / 0x5, a matching XOR checksum and angle < 360 deg");
  m.def(
      "decode_capsule",
      [](const py::buffer& b) {
        const ByteView v = byteView(b, "capsule");
        if (v.size != kCapsuleSize) throw py::value_error("capsule: expected 84 bytes, got " + std::to_string(v.size));
        return decodeCapsule(v.data);
      },
      py::arg("capsule"), "decode 84 bytes without checking them (see capsule_looks_valid)");
  m.def(
      "encode_capsules",
      [](const py::array& start_angle_q6, const py::array& start, const py::array& distance_mm,
         const py::array& dtheta_q3) {
        auto a = intArray<std::uint16_t>(start_angle_q6, "start_angle_q6");
        auto s = intArray<std::uint8_t>(start, "start");
        auto d = intMatrix<std::uint16_t>(distance_mm, "distance_mm", kSamplesPerCapsule);
        auto t = intMatrix<std::int8_t>(dtheta_q3, "dtheta_q3", kSamplesPerCapsule);
        const py::ssize_t n = a.size();
        if (s.size() != n || d.shape(0) != n || t.shape(0) != n)
          throw py::value_error("encode_capsules: the four arrays must describe the same number of capsules");
        std::vector<std::uint8_t> out;
        out.reserve(static_cast<std::size_t>(n) * kCapsuleSize);
        for (py::ssize_t i = 0; i < n; ++i) {
          ExpressCapsule c;
          c.start_angle_q6 = a.data()[i];
          c.start = s.data()[i] != 0;
          for (std::size_t k = 0; k < kSamplesPerCapsule; ++k) {
            c.distance_mm[k] = d.data()[i * kSamplesPerCapsule + k];
            c.dtheta_q3[k] = t.data()[i * kSamplesPerCapsule + k];
          }
          encodeCapsule(c, out);
        }
        return toBytes(out);
      },
      py::arg("start_angle_q6"), py::arg("start"), py::arg("distance_mm"), py::arg("dtheta_q3"),
      "Encode n capsules: start_angle_q6 (n,), start (n,), distance_mm (n, 32) [mm, clipped to 14 bits], "
      "dtheta_q3 (n, 32) [deg/8, clipped to -32..31]");
  m.def(
      "parse_info",
      [](const py::buffer& b) {
        const ByteView v = byteView(b, "payload");
        return parseInfo(v.data, v.size);
      },
      py::arg("payload"), "GET_INFO payload (20 bytes) or None");
  m.def(
      "parse_health",
      [](const py::buffer& b) {
        const ByteView v = byteView(b, "payload");
        return parseHealth(v.data, v.size);
      },
      py::arg("payload"), "GET_HEALTH payload (3 bytes) or None");
  m.def(
      "parse_sample_rate",
      [](const py::buffer& b) {
        const ByteView v = byteView(b, "payload");
        return parseSampleRate(v.data, v.size);
      },
      py::arg("payload"), "GET_SAMPLERATE payload (4 bytes) or None");

  py::class_<DecoderStats>(m, "DecoderStats")
      .def_readonly("bytes_in", &DecoderStats::bytes_in)
      .def_readonly("samples", &DecoderStats::samples)
      .def_readonly("descriptors", &DecoderStats::descriptors)
      .def_readonly("responses", &DecoderStats::responses)
      .def_readonly("bytes_dropped", &DecoderStats::bytes_dropped)
      .def_readonly("check_failures", &DecoderStats::check_failures)
      .def_readonly("unknown_descriptors", &DecoderStats::unknown_descriptors)
      .def_readonly("capsules", &DecoderStats::capsules, "express capsules that passed their checks")
      .def_readonly("capsule_failures", &DecoderStats::capsule_failures, "in-sync capsules that failed")
      .def_readonly("express_samples", &DecoderStats::express_samples, "samples from capsules")
      .def_readonly("capsules_estimated", &DecoderStats::capsules_estimated,
                    "capsules expanded with the last span (successor lost)")
      .def_readonly("capsules_dropped", &DecoderStats::capsules_dropped,
                    "checked capsules whose samples could not be placed")
      .def("as_dict", [](const DecoderStats& s) { return statsDict(s); });

  py::class_<Response>(m, "Response", "A single response after its descriptor")
      .def_readonly("type", &Response::type)
      .def_property_readonly("payload", [](const Response& r) { return toBytes(r.payload); });

  py::class_<PyDecodeOutput>(m, "DecodeOutput")
      .def_readonly("samples", &PyDecodeOutput::samples, "structured array of SAMPLE_DTYPE")
      .def_readonly("responses", &PyDecodeOutput::responses)
      .def_readonly("descriptors", &PyDecodeOutput::descriptors);

  py::class_<Decoder>(m, "Decoder",
                      "Streaming decoder of the device byte stream (descriptors, single responses, "
                      "5-byte samples and 84-byte express capsules, with resynchronisation)")
      .def(py::init<>())
      .def(
          "feed",
          [](Decoder& d, const py::buffer& data) {
            const ByteView v = byteView(data, "data");
            DecodeOutput out;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(d.callMutex());
              d.feed(v.data, v.size, out);
            }
            PyDecodeOutput r;
            r.samples = toArray(std::move(out.samples));
            r.responses = std::move(out.responses);
            r.descriptors = std::move(out.descriptors);
            return r;
          },
          py::arg("data"))
      .def("reset_stream", lockedMethod(&Decoder::resetStream), "forget buffered bytes and state, keep counters")
      .def("reset", lockedMethod(&Decoder::reset))
      .def("assume_scan_stream", lockedMethod(&Decoder::assumeScanStream))
      .def_property_readonly("stats", lockedMethod(&Decoder::stats))
      .def_property_readonly("in_scan_stream", lockedMethod(&Decoder::inScanStream))
      .def_property_readonly("in_express_stream", lockedMethod(&Decoder::inExpressStream))
      .def_property_readonly("pending", lockedMethod(&Decoder::pending));

  py::class_<Request>(m, "Request")
      .def_readonly("command", &Request::command)
      .def_property_readonly("payload", [](const Request& r) { return toBytes(r.payload); });
  py::class_<RequestDecoderStats>(m, "RequestDecoderStats")
      .def_readonly("requests", &RequestDecoderStats::requests)
      .def_readonly("bytes_dropped", &RequestDecoderStats::bytes_dropped)
      .def_readonly("checksum_errors", &RequestDecoderStats::checksum_errors);
  py::class_<RequestDecoder>(m, "RequestDecoder", "Device side: decodes host requests")
      .def(py::init<>())
      .def(
          "feed",
          [](RequestDecoder& d, const py::buffer& data) {
            const ByteView v = byteView(data, "data");
            std::vector<Request> out;
            d.feed(v.data, v.size, out);
            return out;
          },
          py::arg("data"))
      .def_property_readonly("stats", [](const RequestDecoder& d) { return d.stats(); });

  py::class_<ScanBuildParams>(m, "ScanBuildParams", "LaserScan assembly (rplidar_ros conventions)")
      .def(py::init<>())
      .def_readwrite("inverted", &ScanBuildParams::inverted)
      .def_readwrite("angle_compensate", &ScanBuildParams::angle_compensate)
      .def_readwrite("angle_compensate_multiple", &ScanBuildParams::angle_compensate_multiple)
      .def_readwrite("range_min", &ScanBuildParams::range_min, "[m]")
      .def_readwrite("range_max", &ScanBuildParams::range_max, "[m]")
      .def("validate", &ScanBuildParams::validate);

  py::class_<LaserScanData>(m, "LaserScanData")
      .def_readonly("status", &LaserScanData::status)
      .def_readonly("reason", &LaserScanData::reason)
      .def_readonly("angle_min", &LaserScanData::angle_min, "[rad]")
      .def_readonly("angle_max", &LaserScanData::angle_max, "[rad]")
      .def_readonly("angle_increment", &LaserScanData::angle_increment, "[rad]")
      .def_property_readonly("ranges",
                             [](const LaserScanData& s) { return toArray(std::vector<float>(s.ranges)); })
      .def_property_readonly("intensities",
                             [](const LaserScanData& s) { return toArray(std::vector<float>(s.intensities)); })
      .def_readonly("samples_in", &LaserScanData::samples_in)
      .def_readonly("samples_valid", &LaserScanData::samples_valid);
  m.def(
      "build_scan",
      [](const py::array& samples, const ScanBuildParams& params) {
        const auto s = sampleArray(samples);
        return buildScan(s.first, s.second, params);
      },
      py::arg("samples"), py::arg("params") = ScanBuildParams{},
      "One revolution of samples -> LaserScan body (ROS angle = pi - device angle)");
}

// Python value of a parsed base message.
py::object messageToPython(const base::Message& m) {
  return std::visit(
      [](const auto& x) -> py::object {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same<T, std::monostate>::value) {
          return py::none();
        } else {
          return py::cast(x);
        }
      },
      m);
}

void defineBase(py::module& parent) {
  using namespace base;
  py::module m = parent.def_submodule("base", "STM32 chassis framed protocol (CRC-16/CCITT-FALSE)");
  m.attr("SOF1") = kSof1;
  m.attr("SOF2") = kSof2;
  m.attr("HEADER_SIZE") = kHeaderSize;
  m.attr("CRC_SIZE") = kCrcSize;
  m.attr("MAX_PAYLOAD") = kMaxPayload;
  m.attr("MSG_WHEEL_COMMAND") = msg::kWheelCommand;
  m.attr("MSG_HEARTBEAT") = msg::kHeartbeat;
  m.attr("MSG_ESTOP") = msg::kEStop;
  m.attr("MSG_CONFIG") = msg::kConfig;
  m.attr("MSG_WHEEL_STATE") = msg::kWheelState;
  m.attr("MSG_BATTERY") = msg::kBattery;
  m.attr("MSG_STATUS") = msg::kStatus;
  m.attr("FAULT_ESTOP") = fault::kEStop;
  m.attr("FAULT_WATCHDOG") = fault::kWatchdog;
  m.attr("FAULT_LEFT_MOTOR") = fault::kLeftMotor;
  m.attr("FAULT_RIGHT_MOTOR") = fault::kRightMotor;
  m.attr("FAULT_OVER_CURRENT") = fault::kOverCurrent;
  m.attr("FAULT_UNDER_VOLTAGE") = fault::kUnderVoltage;
  m.attr("FAULT_OVER_TEMPERATURE") = fault::kOverTemperature;
  m.attr("FAULT_COMMAND_CLIPPED") = fault::kCommandClipped;

  py::class_<WheelCommand>(m, "WheelCommand", "host -> chassis wheel set-points")
      .def(py::init([](std::int16_t l, std::int16_t r) { return WheelCommand{l, r}; }), py::arg("left_mm_s") = 0,
           py::arg("right_mm_s") = 0)
      .def_readwrite("left_mm_s", &WheelCommand::left_mm_s, "[mm/s]")
      .def_readwrite("right_mm_s", &WheelCommand::right_mm_s, "[mm/s]")
      .def("__repr__", [](const WheelCommand& c) {
        return "WheelCommand(left_mm_s=" + std::to_string(c.left_mm_s) + ", right_mm_s=" +
               std::to_string(c.right_mm_s) + ")";
      });
  py::class_<Heartbeat>(m, "Heartbeat", "host keep-alive")
      .def(py::init([](std::uint32_t t) { return Heartbeat{t}; }), py::arg("host_time_ms") = 0)
      .def_readwrite("host_time_ms", &Heartbeat::host_time_ms, "[ms]");
  py::class_<EStop>(m, "EStop", "host emergency stop request")
      .def(py::init([](bool e) { return EStop{static_cast<std::uint8_t>(e ? 1 : 0)}; }), py::arg("engaged") = false)
      .def_property(
          "engaged", [](const EStop& e) { return e.engaged != 0; },
          [](EStop& e, bool v) { e.engaged = v ? 1 : 0; });
  py::class_<Config>(m, "Config", "host configuration")
      .def(py::init([](std::uint16_t w) { return Config{w}; }), py::arg("watchdog_ms") = 0)
      .def_readwrite("watchdog_ms", &Config::watchdog_ms, "[ms] 0 = firmware default");
  py::class_<WheelState>(m, "WheelState", "chassis wheel feedback")
      .def(py::init([](std::uint32_t t, std::int32_t lt, std::int32_t rt, std::int16_t ls, std::int16_t rs) {
             return WheelState{t, lt, rt, ls, rs};
           }),
           py::arg("time_ms") = 0, py::arg("left_ticks") = 0, py::arg("right_ticks") = 0, py::arg("left_mm_s") = 0,
           py::arg("right_mm_s") = 0)
      .def_readwrite("time_ms", &WheelState::time_ms, "[ms]")
      .def_readwrite("left_ticks", &WheelState::left_ticks, "[ticks] cumulative")
      .def_readwrite("right_ticks", &WheelState::right_ticks, "[ticks] cumulative")
      .def_readwrite("left_mm_s", &WheelState::left_mm_s, "[mm/s]")
      .def_readwrite("right_mm_s", &WheelState::right_mm_s, "[mm/s]");
  py::class_<Battery>(m, "Battery", "chassis battery report")
      .def(py::init([](std::uint16_t v, std::int16_t c, std::uint8_t p) { return Battery{v, c, p}; }),
           py::arg("voltage_mv") = 0, py::arg("current_ma") = 0, py::arg("percentage") = 255)
      .def_readwrite("voltage_mv", &Battery::voltage_mv, "[mV]")
      .def_readwrite("current_ma", &Battery::current_ma, "[mA] positive = discharging")
      .def_readwrite("percentage", &Battery::percentage, "[%] 255 = unknown");
  py::class_<StatusReport>(m, "StatusReport", "chassis status heartbeat")
      .def(py::init([](std::uint32_t u, std::uint16_t f, std::uint16_t e, std::uint16_t n) {
             return StatusReport{u, f, e, n};
           }),
           py::arg("uptime_ms") = 0, py::arg("fault_flags") = 0, py::arg("rx_crc_errors") = 0,
           py::arg("rx_frames") = 0)
      .def_readwrite("uptime_ms", &StatusReport::uptime_ms, "[ms]")
      .def_readwrite("fault_flags", &StatusReport::fault_flags, "FAULT_* bits")
      .def_readwrite("rx_crc_errors", &StatusReport::rx_crc_errors)
      .def_readwrite("rx_frames", &StatusReport::rx_frames);

  m.def(
      "crc16_ccitt_false",
      [](const py::buffer& b) {
        const ByteView v = byteView(b, "data");
        return crc16CcittFalse(v.data, v.size);
      },
      py::arg("data"), "CRC-16/CCITT-FALSE (0x1021, init 0xFFFF); b'123456789' -> 0x29B1");
  m.def(
      "encode_frame",
      [](std::uint8_t type, std::uint8_t seq, const py::buffer& payload) {
        const ByteView v = byteView(payload, "payload");
        return toBytes(encodeFrame(type, seq, std::vector<std::uint8_t>(v.data, v.data + v.size)));
      },
      py::arg("type"), py::arg("seq"), py::arg("payload"),
      "any frame (also unknown types, for fault injection); ValueError for a payload over MAX_PAYLOAD (64) bytes");
  m.def(
      "encode", [](const WheelCommand& x, std::uint8_t seq) { return toBytes(encode(x, seq)); }, py::arg("message"),
      py::arg("seq") = 0);
  m.def(
      "encode", [](const Heartbeat& x, std::uint8_t seq) { return toBytes(encode(x, seq)); }, py::arg("message"),
      py::arg("seq") = 0);
  m.def(
      "encode", [](const EStop& x, std::uint8_t seq) { return toBytes(encode(x, seq)); }, py::arg("message"),
      py::arg("seq") = 0);
  m.def(
      "encode", [](const Config& x, std::uint8_t seq) { return toBytes(encode(x, seq)); }, py::arg("message"),
      py::arg("seq") = 0);
  m.def(
      "encode", [](const WheelState& x, std::uint8_t seq) { return toBytes(encode(x, seq)); }, py::arg("message"),
      py::arg("seq") = 0);
  m.def(
      "encode", [](const Battery& x, std::uint8_t seq) { return toBytes(encode(x, seq)); }, py::arg("message"),
      py::arg("seq") = 0);
  m.def(
      "encode", [](const StatusReport& x, std::uint8_t seq) { return toBytes(encode(x, seq)); }, py::arg("message"),
      py::arg("seq") = 0);
  m.def(
      "parse_message",
      [](std::uint8_t type, const py::buffer& payload) {
        const ByteView v = byteView(payload, "payload");
        return messageToPython(parseMessage(type, v.data, v.size));
      },
      py::arg("type"), py::arg("payload"), "typed message, or None for an unknown type / wrong size");
  m.def("payload_size", &payloadSize, py::arg("type"));

  py::class_<DecoderStats>(m, "DecoderStats")
      .def_readonly("bytes_in", &DecoderStats::bytes_in)
      .def_readonly("frames", &DecoderStats::frames)
      .def_readonly("crc_errors", &DecoderStats::crc_errors)
      .def_readonly("length_errors", &DecoderStats::length_errors)
      .def_readonly("bytes_dropped", &DecoderStats::bytes_dropped)
      .def_readonly("unknown_types", &DecoderStats::unknown_types)
      .def_readonly("payload_errors", &DecoderStats::payload_errors)
      .def_readonly("seq_gaps", &DecoderStats::seq_gaps)
      .def("as_dict", [](const DecoderStats& s) { return statsDict(s); });

  py::class_<Frame>(m, "Frame", "a CRC-checked frame")
      .def_readonly("type", &Frame::type)
      .def_readonly("seq", &Frame::seq)
      .def_property_readonly("payload", [](const Frame& f) { return toBytes(f.payload); })
      .def_property_readonly("message", [](const Frame& f) { return messageToPython(f.message); },
                             "typed message, None for an unknown type or a wrong payload size");

  py::class_<FrameDecoder>(m, "FrameDecoder", "streaming frame decoder with resynchronisation and counters")
      .def(py::init<>())
      .def(
          "feed",
          [](FrameDecoder& d, const py::buffer& data) {
            const ByteView v = byteView(data, "data");
            std::vector<Frame> out;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(d.callMutex());
              d.feed(v.data, v.size, out);
            }
            return out;
          },
          py::arg("data"), "feed bytes, return the frames they completed")
      .def("reset_stream", lockedMethod(&FrameDecoder::resetStream))
      .def("reset", lockedMethod(&FrameDecoder::reset))
      .def_property_readonly("stats", lockedMethod(&FrameDecoder::stats))
      .def_property_readonly("pending", lockedMethod(&FrameDecoder::pending));
}

void defineDiffDrive(py::module& m) {
  py::enum_<WheelCommandStatus>(m, "WheelCommandStatus")
      .value("OK", WheelCommandStatus::kOk)
      .value("SATURATED", WheelCommandStatus::kSaturated)
      .value("INVALID_INPUT", WheelCommandStatus::kInvalidInput);
  py::class_<WheelSpeeds>(m, "WheelSpeeds")
      .def_readonly("left", &WheelSpeeds::left, "[m/s]")
      .def_readonly("right", &WheelSpeeds::right, "[m/s]")
      .def_readonly("status", &WheelSpeeds::status)
      .def_readonly("scale", &WheelSpeeds::scale)
      .def_readonly("reason", &WheelSpeeds::reason);
  m.def("wheel_speeds_from_twist", &wheelSpeedsFromTwist, py::arg("v"), py::arg("w"), py::arg("track_width"),
        py::arg("max_wheel_speed"),
        "Inverse of eq. 1 (v_l = v - w B/2, v_r = v + w B/2), both wheels scaled to keep the curvature "
        "when one exceeds max_wheel_speed; ValueError on a bad track_width / max_wheel_speed");
  m.def(
      "twist_from_wheel_speeds",
      [](double l, double r, double b) {
        const Twist2D t = twistFromWheelSpeeds(l, r, b);
        return py::make_tuple(t.v, t.w);
      },
      py::arg("left"), py::arg("right"), py::arg("track_width"), "eq. 1: (v, w) from wheel speeds");
  m.def(
      "integrate_arc",
      [](double x, double y, double yaw, double v, double w, double dt) {
        const Pose2D p = integrateArc(Pose2D(x, y, yaw), v, w, dt);
        return py::make_tuple(p.x, p.y, p.yaw);
      },
      py::arg("x"), py::arg("y"), py::arg("yaw"), py::arg("v"), py::arg("w"), py::arg("dt"),
      "exact arc of a constant twist over dt -> (x, y, yaw)");
  m.def(
      "integrate_wheel_travel",
      [](double x, double y, double yaw, double dl, double dr, double b) {
        const Pose2D p = integrateWheelTravel(Pose2D(x, y, yaw), dl, dr, b);
        return py::make_tuple(p.x, p.y, p.yaw);
      },
      py::arg("x"), py::arg("y"), py::arg("yaw"), py::arg("d_left"), py::arg("d_right"), py::arg("track_width"),
      "odometry step from wheel travel [m] -> (x, y, yaw)");
}

}  // namespace

void defineProtocols(py::module& m) {
  defineRplidar(m);
  defineBase(m);
  defineDiffDrive(m);
}

}  // namespace bindings
}  // namespace orchard_plugins
