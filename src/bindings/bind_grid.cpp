// Bindings of the grid helpers: the exact distance field and costmap_2d-style inflation.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <sstream>

#include "call_lock.h"
#include "grid_array.h"
#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/inflation.h"

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {

namespace {
using Origin = std::pair<double, double>;

py::array_t<float> fieldView(const DistanceField& df) {
  // A read-only (height, width) view of the field's buffer; the capsule holds a reference to
  // the buffer, so the view stays valid even if the field reallocates or is destroyed.
  auto keep = new std::shared_ptr<const std::vector<float>>(df.shared());
  py::capsule owner(keep, [](void* p) {
    delete static_cast<std::shared_ptr<const std::vector<float>>*>(p);
  });
  const auto h = static_cast<py::ssize_t>(df.height());
  const auto w = static_cast<py::ssize_t>(df.width());
  py::array_t<float> a({h, w}, {static_cast<py::ssize_t>(sizeof(float)) * w,
                                static_cast<py::ssize_t>(sizeof(float))},
                       (*keep)->data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
}  // namespace

void defineGrid(py::module& m) {
  m.attr("COST_FREE") = cost::kFree;
  m.attr("COST_INSCRIBED") = cost::kInscribed;
  m.attr("COST_LETHAL") = cost::kLethal;
  m.attr("COST_UNKNOWN") = cost::kUnknown;

  py::class_<DistanceField>(m, "DistanceField",
                            "Exact Euclidean distance [m] of every cell centre to the nearest "
                            "obstacle cell centre (Felzenszwalb-Huttenlocher), cached by content.")
      .def(py::init<>())
      .def(
          "update",
          [](DistanceField& self, const py::array& costs, double resolution, Origin origin,
             int obstacle_threshold) {
            if (obstacle_threshold < 1 || obstacle_threshold > 255)
              throw py::value_error("obstacle_threshold must be in 1..255");
            const GridView g = gridFromArray(costs, resolution, origin);
            if (g.width > 0 && g.height > 0 && !g.valid())
              throw py::value_error("resolution must be finite and > 0 and origin finite");
            return lockedNoGil(self, [&]() { return self.update(g, static_cast<std::uint8_t>(obstacle_threshold)); });
          },
          py::arg("costs"), py::arg("resolution") = GridView().resolution, py::arg("origin") = Origin(0.0, 0.0),
          py::arg("obstacle_threshold") = static_cast<int>(cost::kLethal),
          "Recomputes from a 2-D uint8 array (rows = y, cols = x) unless size, resolution, origin, "
          "threshold and contents are unchanged; returns True when it recomputed. Thread-safe: "
          "concurrent calls on one field run one after the other (the first computes, the others "
          "find it cached).")
      .def("invalidate", lockedMethod(&DistanceField::invalidate), "Forces the next update() to recompute.")
      .def("distance", lockedMethod(&DistanceField::distance), py::arg("x"), py::arg("y"),
           "[m] at cell (x, y); 0 outside the field")
      .def("distance_at", lockedMethod(&DistanceField::distanceAt), py::arg("wx"), py::arg("wy"),
           "[m] at the cell holding world point (wx, wy); 0 outside the grid")
      .def_property_readonly("data",
                             [](const DistanceField& df) {
                               std::lock_guard<std::mutex> lock(df.callMutex());
                               return fieldView(df);
                             },
                             "(height, width) float32 read-only view of the distances [m] "
                             "(no copy; refreshed in place by an update of the same size, so "
                             "read it while no other thread updates this field)")
      .def_property_readonly("width", lockedMethod(&DistanceField::width))
      .def_property_readonly("height", lockedMethod(&DistanceField::height))
      .def_property_readonly("resolution", lockedMethod(&DistanceField::resolution))
      .def_property_readonly("origin_x", lockedMethod(&DistanceField::originX))
      .def_property_readonly("origin_y", lockedMethod(&DistanceField::originY))
      .def_property_readonly("threshold", lockedMethod(&DistanceField::threshold))
      .def_property_readonly("has_obstacles", lockedMethod(&DistanceField::hasObstacles))
      .def_property_readonly("last_compute_ms", lockedMethod(&DistanceField::lastComputeMs))
      .def_property_readonly("last_update_ms", lockedMethod(&DistanceField::lastUpdateMs))
      .def_property_readonly("compute_count", lockedMethod(&DistanceField::computeCount))
      .def_property_readonly_static("bytes_per_cell",
                                    [](py::object) { return DistanceField::kBytesPerCell; });

  py::class_<InflationParams>(m, "InflationParams", "costmap_2d inflation layer parameters")
      .def(py::init<>())
      .def_readwrite("inscribed_radius", &InflationParams::inscribed_radius, "[m]")
      .def_readwrite("inflation_radius", &InflationParams::inflation_radius, "[m]")
      .def_readwrite("cost_scaling_factor", &InflationParams::cost_scaling_factor, "[1/m]")
      .def("validate", &InflationParams::validate, "Empty string when usable, else the reason.")
      .def("__repr__", [](const InflationParams& p) {
        std::ostringstream s;
        s << "InflationParams(inscribed_radius=" << p.inscribed_radius
          << ", inflation_radius=" << p.inflation_radius
          << ", cost_scaling_factor=" << p.cost_scaling_factor << ")";
        return s.str();
      });

  m.def(
      "inflate_costs",
      [](const py::array& costs, double resolution, Origin origin, const InflationParams& params,
         DistanceField* distance_field, int obstacle_threshold) {
        const GridView g = gridFromArray(costs, resolution, origin);
        if (!g.valid()) throw py::value_error("costs must be non-empty, resolution finite and > 0");
        const std::string err = params.validate();
        if (!err.empty()) throw py::value_error("invalid InflationParams: " + err);
        if (obstacle_threshold < 1 || obstacle_threshold > 255)
          throw py::value_error("obstacle_threshold must be in 1..255");
        py::array_t<std::uint8_t> out({costs.shape(0), costs.shape(1)});
        std::uint8_t* o = out.mutable_data();
        {
          py::gil_scoped_release nogil;
          DistanceField local;
          DistanceField& df = distance_field ? *distance_field : local;
          std::lock_guard<std::mutex> lock(df.callMutex());
          df.update(g, static_cast<std::uint8_t>(obstacle_threshold));
          inflateCosts(g, df, params, o);
        }
        return out;
      },
      py::arg("costs"), py::arg("resolution") = GridView().resolution, py::arg("origin") = Origin(0.0, 0.0),
      py::arg("params") = InflationParams(), py::arg("distance_field") = nullptr,
      py::arg("obstacle_threshold") = static_cast<int>(cost::kLethal),
      "Inflated copy of a uint8 cost array like costmap_2d's inflation layer. A DistanceField "
      "passed in is updated (cached) and reused.");
}

}  // namespace bindings
}  // namespace orchard_plugins
