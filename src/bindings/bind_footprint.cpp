// Bindings of the robot footprint (polygon, circle or rectangle) and its collision test.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "orchard_plugins/footprint.h"

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {

void defineFootprint(py::module& m) {
  using Polygon = std::vector<std::pair<double, double>>;
  using Pose3 = std::tuple<double, double, double>;
  const Footprint defaults;  // the keywords' defaults are the struct's
  py::class_<Footprint>(m, "Footprint",
                        "Robot outline in base_link: a polygon (convex or not), a circle (radius > 0) "
                        "or the length x width rectangle, with its covering circles")
      .def(py::init([](const Polygon& polygon, double radius, double length, double width, double padding,
                       double circle_spacing) {
             Footprint f;
             f.polygon = polygon;
             f.radius = radius;
             f.length = length;
             f.width = width;
             f.padding = padding;
             f.circle_spacing = circle_spacing;
             const std::string err = f.validate();
             if (!err.empty()) throw py::value_error("invalid footprint: " + err);
             f.build();
             return f;
           }),
           py::arg("polygon") = Polygon(), py::arg("radius") = defaults.radius, py::arg("length") = defaults.length,
           py::arg("width") = defaults.width, py::arg("padding") = defaults.padding,
           py::arg("circle_spacing") = defaults.circle_spacing)
      .def_readonly("circular", &Footprint::circular, "the shape is one circle")
      .def_readonly("padding", &Footprint::padding, "[m] clearance a rollout must keep")
      .def_readonly("vertices", &Footprint::vertices, "outline polygon [m] (empty for a circle)")
      .def_readonly("circle_radius", &Footprint::circle_radius, "[m] radius of the covering circles")
      .def_readonly("inscribed_radius", &Footprint::inscribed, "[m] nearest outline edge to base_link")
      .def_readonly("circumscribed_radius", &Footprint::circumradius, "[m] farthest outline point")
      .def_property_readonly(
          "circles",
          [](const Footprint& f) {
            py::array_t<double> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(f.cx.size()), 2});
            auto v = a.mutable_unchecked<2>();
            for (std::size_t j = 0; j < f.cx.size(); ++j) {
              v(static_cast<py::ssize_t>(j), 0) = f.cx[j];
              v(static_cast<py::ssize_t>(j), 1) = f.cy[j];
            }
            return a;
          },
          "(n, 2) covering circle centres in base_link [m]")
      .def(
          "distance_to",
          [](const Footprint& f, Pose3 pose, std::pair<double, double> point) {
            const double yaw = std::get<2>(pose);
            return f.distanceTo(std::get<0>(pose), std::get<1>(pose), std::cos(yaw), std::sin(yaw), point.first,
                                point.second);
          },
          py::arg("pose"), py::arg("point"), "[m] distance of a world point to the footprint at pose (0 inside)")
      .def(
          "clearance",
          [](const Footprint& f, const DistanceField& df, Pose3 pose) {
            return f.clearance(df, std::get<0>(pose), std::get<1>(pose), std::get<2>(pose));
          },
          py::arg("field"), py::arg("pose"),
          "[m] min over the covering circles of field distance - radius (negative = collision)")
      .def(
          "collides",
          [](const Footprint& f, const DistanceField& df, Pose3 pose, double margin) {
            return f.collides(df, std::get<0>(pose), std::get<1>(pose), std::get<2>(pose), margin);
          },
          py::arg("field"), py::arg("pose"), py::arg("margin") = 0.0, "clearance() < margin")
      .def("__repr__", [](const Footprint& f) {
        std::ostringstream s;
        s << "Footprint(" << (f.circular ? "circle" : "polygon") << ", vertices=" << f.vertices.size()
          << ", inscribed_radius=" << f.inscribed << ", circumscribed_radius=" << f.circumradius << ")";
        return s.str();
      });
  m.def("polygon_radii", &polygonRadii, py::arg("polygon"),
        "costmap_2d's calculateMinAndMaxDistances: (inscribed, circumscribed) radius [m]");
}

}  // namespace bindings
}  // namespace orchard_plugins
