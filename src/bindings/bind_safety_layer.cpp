// Bindings of the independent safety layer (raw scan -> stop / slow-down zones on cmd_vel).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "call_lock.h"
#include "orchard_plugins/safety_layer.h"

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {

void defineSafetyLayer(py::module& m) {
  using Pose3 = std::tuple<double, double, double>;
  py::class_<SafetyLayerParams>(m, "SafetyLayerParams", "Safety layer parameters (stop and slow-down zones)")
      .def(py::init<>())
      .def_readwrite("stop_margin", &SafetyLayerParams::stop_margin, "[m] clearance the footprint must keep to every scan point")
      .def_readwrite("slow_margin", &SafetyLayerParams::slow_margin, "[m] clearance below which the speed is scaled down")
      .def_readwrite("slow_min_scale", &SafetyLayerParams::slow_min_scale, "[-] speed fraction at the slow zone's inner edge")
      .def_readwrite("horizon", &SafetyLayerParams::horizon, "[s] how long the command is rolled forward")
      .def_readwrite("latency", &SafetyLayerParams::latency, "[s] cmd_vel to wheels")
      .def_readwrite("accel_v", &SafetyLayerParams::accel_v, "[m/s^2] linear acceleration toward the command")
      .def_readwrite("accel_w", &SafetyLayerParams::accel_w, "[rad/s^2] angular acceleration")
      .def_readwrite("brake_decel", &SafetyLayerParams::brake_decel, "[m/s^2] emergency deceleration")
      .def_readwrite("sim_dt", &SafetyLayerParams::sim_dt, "[s] rollout sample period")
      .def_readwrite("scan_timeout", &SafetyLayerParams::scan_timeout, "[s] an older scan -> zero command")
      .def_readwrite("max_invalid_fraction", &SafetyLayerParams::max_invalid_fraction, "[-] NaN beams above this share -> zero command")
      .def_readwrite("bisection_steps", &SafetyLayerParams::bisection_steps, "halvings of the largest safe fraction")
      .def("validate", &SafetyLayerParams::validate);
  py::class_<SafetyResult>(m, "SafetyResult", "The command the safety layer lets through, and why")
      .def_readonly("v", &SafetyResult::v, "[m/s] command to send")
      .def_readonly("w", &SafetyResult::w, "[rad/s]")
      .def_readonly("fraction", &SafetyResult::fraction, "[-] sent over asked (0 on a stop)")
      .def_property_readonly("state", [](const SafetyResult& r) { return std::string(safetyStateName(r.state)); },
                             "'clear', 'slow' or 'stop'")
      .def_readonly("reason", &SafetyResult::reason, "empty when clear, else why")
      .def_property_readonly(
          "nearest",
          [](const SafetyResult& r) -> py::object {
            if (!r.has_nearest) return py::none();
            return py::make_tuple(r.nearest_x, r.nearest_y, r.nearest_distance);
          },
          "(x, y, footprint distance) [m] of the nearest scan point in base_link at the scan stamp, or None")
      .def_readonly("min_clearance", &SafetyResult::min_clearance, "[m] least point distance over the sent command's rollout, of the points within reach (inf: none)");
  py::class_<SafetyLayer>(m, "SafetyLayer", "Stop and slow-down zones around the footprint on the raw scan")
      .def(py::init([](const SafetyLayerParams& params, const Footprint& footprint) {
             try {
               return SafetyLayer(params, footprint);
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           }),
           py::arg("params") = SafetyLayerParams(), py::arg("footprint") = Footprint())
      .def_property_readonly("params", lockedMethod(&SafetyLayer::params))
      .def_property_readonly("point_count", lockedMethod(&SafetyLayer::pointCount))
      .def(
          "set_scan",
          [](SafetyLayer& self, const py::object& ranges_obj, double angle_min, double angle_increment,
             double range_min, double range_max, const py::object& mount, double stamp) {
            auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(ranges_obj);
            if (!arr || arr.ndim() != 1) throw py::value_error("ranges must be a 1-D array of numbers");
            std::vector<double> ranges(arr.data(), arr.data() + arr.shape(0));
            std::vector<Pose2D> mounts;
            auto ma = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(mount);
            if (ma && ma.ndim() == 2) {
              if (ma.shape(1) != 3) throw py::value_error("mount must be (x, y, yaw) or an (N, 3) array");
              auto a = ma.unchecked<2>();
              for (py::ssize_t i = 0; i < ma.shape(0); ++i) mounts.emplace_back(a(i, 0), a(i, 1), a(i, 2));
            } else {
              const Pose3 p = mount.cast<Pose3>();
              mounts.emplace_back(std::get<0>(p), std::get<1>(p), std::get<2>(p));
            }
            return lockedNoGil(self, [&] {
              return self.setScan(ranges, angle_min, angle_increment, range_min, range_max, mounts, stamp);
            });
          },
          py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"), py::arg("range_min"),
          py::arg("range_max"), py::arg("mount"), py::arg("stamp"),
          "A scan in its laser frame (mount: the laser in base_link, one pose or one per beam); returns '' "
          "or why it is unusable")
      .def(
          "set_points",
          [](SafetyLayer& self, const std::vector<double>& xs, const std::vector<double>& ys, double stamp) {
            lockedNoGil(self, [&] {
              self.setPoints(xs, ys, stamp);
              return 0;
            });
          },
          py::arg("xs"), py::arg("ys"), py::arg("stamp"), "Scan points already in base_link at stamp")
      .def("clear_scan", lockedMethod(&SafetyLayer::clearScan))
      .def("invalidate", lockedMethod(&SafetyLayer::invalidate), py::arg("why"),
           "Forgets the scan as unusable: every command is a stop with this reason")
      .def(
          "filter",
          [](const SafetyLayer& self, double v, double w, std::pair<double, double> velocity, double now) {
            return lockedNoGil(self, [&] { return self.filter(v, w, velocity.first, velocity.second, now); });
          },
          py::arg("v"), py::arg("w"), py::arg("velocity"), py::arg("now"),
          "The command to send for the planner's (v, w), the current twist (v0, w0), at time now [s]");
}

}  // namespace bindings
}  // namespace orchard_plugins
