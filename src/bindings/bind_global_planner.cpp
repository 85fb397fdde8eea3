// Bindings of the improved A* global planner (eq. 5-6) and the eq. 7 path smoother.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>
#include <tuple>

#include "call_lock.h"
#include "grid_array.h"
#include "pose_array.h"
#include "orchard_plugins/improved_astar.h"
#include "orchard_plugins/path_smoother.h"

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {

namespace {
using Origin = std::pair<double, double>;
using PoseTuple = std::tuple<double, double, double>;
static_assert(sizeof(Pose2D) == 3 * sizeof(double), "Pose2D must be three packed doubles");

// (N, 3) float64 view of a pose vector owned by `owner` (no copy).
py::array posesView(const std::vector<Pose2D>& poses, py::handle owner) {
  const auto n = static_cast<py::ssize_t>(poses.size());
  const double* p = poses.empty() ? nullptr : &poses[0].x;
  py::array_t<double> a({n, static_cast<py::ssize_t>(3)},
                        {static_cast<py::ssize_t>(sizeof(Pose2D)), static_cast<py::ssize_t>(sizeof(double))},
                        p, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

std::vector<PathSmoother::Vec2> pointsFromArray(const py::array& pts) {
  if (!pts.dtype().is(py::dtype::of<double>()))
    throw py::value_error("points must have dtype float64 (got " + std::string(py::str(pts.dtype())) + ")");
  if (pts.ndim() != 2 || pts.shape(1) < 2)
    throw py::value_error("points must be an (N, 2) or (N, 3) array");
  auto r = pts.unchecked<double, 2>();
  std::vector<PathSmoother::Vec2> v;
  v.reserve(static_cast<std::size_t>(pts.shape(0)));
  for (py::ssize_t i = 0; i < pts.shape(0); ++i) {
    if (!std::isfinite(r(i, 0)) || !std::isfinite(r(i, 1))) throw py::value_error("points must be finite");
    v.emplace_back(r(i, 0), r(i, 1));
  }
  return v;
}

}  // namespace

void defineGlobalPlanner(py::module& m) {
  py::enum_<Heuristic>(m, "Heuristic", "Heuristic h of eq. 5")
      .value("octile", Heuristic::kOctile)
      .value("euclidean", Heuristic::kEuclidean)
      .value("zero", Heuristic::kZero);

  py::enum_<PlanStatus>(m, "PlanStatus", "Outcome of ImprovedAStar.plan")
      .value("ok", PlanStatus::kOk)
      .value("invalid_map", PlanStatus::kInvalidMap)
      .value("empty_map", PlanStatus::kEmptyMap)
      .value("invalid_resolution", PlanStatus::kInvalidResolution)
      .value("non_finite_start", PlanStatus::kNonFiniteStart)
      .value("non_finite_goal", PlanStatus::kNonFiniteGoal)
      .value("start_off_map", PlanStatus::kStartOffMap)
      .value("goal_off_map", PlanStatus::kGoalOffMap)
      .value("start_occupied", PlanStatus::kStartOccupied)
      .value("goal_occupied", PlanStatus::kGoalOccupied)
      .value("no_path", PlanStatus::kNoPath)
      .value("expansion_limit", PlanStatus::kExpansionLimit)
      .value("invalid_params", PlanStatus::kInvalidParams);
  m.def("plan_status_name", &planStatusName, py::arg("status"));

  py::class_<AStarParams>(m, "AStarParams", "Improved A* parameters (eq. 5-7); units in the docs")
      .def(py::init<>())
      .def_readwrite("l1", &AStarParams::l1, "[-] weight of the path length g")
      .def_readwrite("l2", &AStarParams::l2, "[-] weight of the heuristic h")
      .def_readwrite("l3", &AStarParams::l3, "[1/m] weight of the clearance penalty P (0: traditional)")
      .def_readwrite("alpha", &AStarParams::alpha, "[1/m] growth rate of P inside r_safe")
      .def_readwrite("r_safe", &AStarParams::r_safe, "[m] safety distance of eq. 6")
      .def_readwrite("inscribed_radius", &AStarParams::inscribed_radius, "[m] hard clearance floor")
      .def_readwrite("min_trunk_clearance", &AStarParams::min_trunk_clearance,
                     "[m] trunk floor where room exists: the search first keeps d >= inscribed_radius + this, else plans on inscribed_radius alone (0: off; traditional preset 0)")
      .def_readwrite("path_check_clearance", &AStarParams::path_check_clearance,
                     "[m] blocked-path test clearance (check_path); 0 = lethal cells only")
      .def_readwrite("allow_unknown", &AStarParams::allow_unknown, "unknown cells are traversable")
      .def_readwrite("allow_inscribed", &AStarParams::allow_inscribed,
                     "cells of cost INSCRIBED (253) may be on a path (default False)")
      .def_readwrite("default_tolerance", &AStarParams::default_tolerance, "[m] goal tolerance")
      .def_readwrite("keep_side", &AStarParams::keep_side, "side of the start-goal line a detour takes: 1 left, -1 right, 0 either")
      .def_readwrite("keep_side_band", &AStarParams::keep_side_band, "[m] how far the kept side reaches (beyond it a step costs as on the other side)")
      .def_readwrite("keep_side_weight", &AStarParams::keep_side_weight, "[1/m] cost per metre of a step on the other side, per metre of offset (capped at 1 m)")
      .def_readwrite("escape_start", &AStarParams::escape_start,
                     "leave a non-lethal blocked start cell along non-decreasing clearance")
      .def_readwrite("heuristic", &AStarParams::heuristic, "octile, euclidean or zero")
      .def_readwrite("lethal_cost", &AStarParams::lethal_cost, "[cost] obstacle threshold")
      .def_readwrite("max_expansions", &AStarParams::max_expansions, "[-] 0 = no cap")
      .def_readwrite("smooth", &AStarParams::smooth, "eq. 7 smoothing on")
      .def_readwrite("resample_step", &AStarParams::resample_step, "[m] 0 = one resolution")
      .def_readwrite("corner_fraction", &AStarParams::corner_fraction, "[-] (0, 0.5]")
      .def_readwrite("max_corner_cut", &AStarParams::max_corner_cut, "[m]")
      .def("validate", &AStarParams::validate, "Empty string when usable, else the problems.")
      .def_static("preset", &AStarParams::preset, py::arg("name"), "'improved' or 'traditional'")
      .def("smoother_params", &AStarParams::smootherParams)
      .def("__repr__", [](const AStarParams& p) {
        std::ostringstream s;
        s << "AStarParams(l1=" << p.l1 << ", l2=" << p.l2 << ", l3=" << p.l3 << ", alpha=" << p.alpha
          << ", r_safe=" << p.r_safe << ", inscribed_radius=" << p.inscribed_radius
          << ", allow_unknown=" << (p.allow_unknown ? "True" : "False")
          << ", allow_inscribed=" << (p.allow_inscribed ? "True" : "False")
          << ", default_tolerance=" << p.default_tolerance
          << ", smooth=" << (p.smooth ? "True" : "False") << ")";
        return s.str();
      });

  py::class_<SmootherParams>(m, "SmootherParams", "Path smoother parameters (eq. 7)")
      .def(py::init<>())
      .def_readwrite("resample_step", &SmootherParams::resample_step, "[m] 0 = one resolution")
      .def_readwrite("r_safe", &SmootherParams::r_safe, "[m]")
      .def_readwrite("inscribed_radius", &SmootherParams::inscribed_radius, "[m]")
      .def_readwrite("corner_fraction", &SmootherParams::corner_fraction, "[-] (0, 0.5]")
      .def_readwrite("max_corner_cut", &SmootherParams::max_corner_cut, "[m]")
      .def_readwrite("shrink_steps", &SmootherParams::shrink_steps, "[-]")
      .def_readwrite("simplify", &SmootherParams::simplify)
      .def("validate", &SmootherParams::validate);

  py::class_<SmoothStats>(m, "SmoothStats")
      .def_readonly("input_points", &SmoothStats::input_points)
      .def_readonly("vertices", &SmoothStats::vertices)
      .def_readonly("corners_full", &SmoothStats::corners_full)
      .def_readonly("corners_reduced", &SmoothStats::corners_reduced)
      .def_readonly("corners_raw", &SmoothStats::corners_raw)
      .def_readonly("ms", &SmoothStats::ms);

  py::class_<PlanResult>(m, "PlanResult", "Outcome of ImprovedAStar.plan")
      .def_readonly("status", &PlanResult::status)
      .def_readonly("message", &PlanResult::message)
      .def_property_readonly("poses", [](py::object self) {
        return posesView(self.cast<const PlanResult&>().poses, self);
      }, "(N, 3) float64 read-only view: x, y, yaw")
      .def_readonly("length", &PlanResult::length, "[m]")
      .def_readonly("min_clearance", &PlanResult::min_clearance, "[m]")
      .def_readonly("expansions", &PlanResult::expansions)
      .def_readonly("raw_cells", &PlanResult::raw_cells)
      .def_readonly("goal_adjusted", &PlanResult::goal_adjusted)
      .def_readonly("start_escaped", &PlanResult::start_escaped)
      .def_readonly("distance_field_cached", &PlanResult::distance_field_cached)
      .def_readonly("compute_ms", &PlanResult::compute_ms)
      .def_readonly("distance_field_ms", &PlanResult::distance_field_ms)
      .def_readonly("search_ms", &PlanResult::search_ms)
      .def_readonly("smooth_ms", &PlanResult::smooth_ms)
      .def_readonly("smoothing", &PlanResult::smoothing)
      .def("ok", &PlanResult::ok);

  py::class_<PathCheckResult>(m, "PathCheckResult", "Outcome of ImprovedAStar.check_path")
      .def_readonly("blocked", &PathCheckResult::blocked)
      .def_readonly("blocked_s", &PathCheckResult::blocked_s, "[m] along the path from the robot's nearest pose")
      .def_readonly("blocked_x", &PathCheckResult::blocked_x, "[m]")
      .def_readonly("blocked_y", &PathCheckResult::blocked_y, "[m]")
      .def_readonly("min_clearance", &PathCheckResult::min_clearance, "[m]")
      .def_readonly("checked", &PathCheckResult::checked)
      .def("__repr__", [](const PathCheckResult& r) {
        return "PathCheckResult(blocked=" + std::string(r.blocked ? "True" : "False") +
               ", blocked_s=" + std::to_string(r.blocked_s) + ", min_clearance=" + std::to_string(r.min_clearance) + ")";
      });

  py::class_<ImprovedAStar>(m, "ImprovedAStar", "8-connected improved A* (eq. 5-6) + eq. 7 smoothing")
      .def(py::init<const AStarParams&>(), py::arg("params") = AStarParams())
      .def_property(
          "params", lockedMethod(&ImprovedAStar::params),
          [](ImprovedAStar& self, const AStarParams& p) {
            const std::string err = p.validate();
            if (!err.empty()) throw py::value_error("invalid AStarParams: " + err);
            lockedNoGil(self, [&]() { self.setParams(p); });
          },
          "A copy of the parameters; assign a whole AStarParams to change them (validated).")
      .def(
          "plan",
          [](ImprovedAStar& self, const py::array& costs, double resolution, Origin origin,
             PoseTuple start, PoseTuple goal) {
            const GridView g = gridFromArray(costs, resolution, origin);
            const Pose2D s(std::get<0>(start), std::get<1>(start), std::get<2>(start));
            const Pose2D e(std::get<0>(goal), std::get<1>(goal), std::get<2>(goal));
            py::gil_scoped_release nogil;
            // The planner and its distance field (which `distance_field` exposes) together.
            std::scoped_lock lock(self.callMutex(), self.distanceField().callMutex());
            return self.plan(g, s, e);
          },
          py::arg("costs"), py::arg("resolution"), py::arg("origin"), py::arg("start"), py::arg("goal"),
          "Plans on a 2-D uint8 cost array (rows = y); never raises for a bad start/goal/map: see status. "
          "Thread-safe: concurrent calls on one planner run one after the other (its buffers are "
          "per object); separate planners run in parallel.")
      .def(
          "check_path",
          [](ImprovedAStar& self, const py::array& costs, double resolution, Origin origin,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& path, double x, double y,
             double skip, double distance) {
            if (path.size() != 0 && (path.ndim() != 2 || path.shape(1) != 3))
              throw py::value_error("path must be an (n, 3) array of (x, y, yaw)");
            const GridView g = gridFromArray(costs, resolution, origin);
            const std::size_t n = path.size() == 0 ? 0 : static_cast<std::size_t>(path.shape(0));
            const double* p = path.data();
            py::gil_scoped_release nogil;
            std::scoped_lock lock(self.callMutex(), self.distanceField().callMutex());
            return self.checkPath(g, p, n, x, y, skip, distance);
          },
          py::arg("costs"), py::arg("resolution"), py::arg("origin"), py::arg("path"), py::arg("x"), py::arg("y"),
          py::arg("skip"), py::arg("distance"),
          "Would this planner still make `path`: every point of the stretch [skip, skip + distance] m after "
          "the pose nearest (x, y) at least path_check_clearance from a lethal cell (0: not on a lethal cell)?")
      .def_property_readonly("distance_field", &ImprovedAStar::distanceField, py::return_value_policy::reference_internal)
      .def_property_readonly("memory_bytes", lockedMethod(&ImprovedAStar::memoryBytes))
      .def_property_readonly("heap_peak", lockedMethod(&ImprovedAStar::heapPeak))
      .def_property_readonly_static("bytes_per_cell", [](py::object) { return ImprovedAStar::kBytesPerCell; });

  m.def(
      "smooth_path",
      [](const py::array& points, double goal_yaw, const DistanceField& df, const SmootherParams& p) {
        const std::string err = p.validate();
        if (!err.empty()) throw py::value_error("invalid SmootherParams: " + err);
        const auto pts = pointsFromArray(points);
        SmoothStats st;
        const auto poses = lockedNoGil(df, [&]() { return PathSmoother(p).smooth(pts, goal_yaw, df, &st); });
        return py::make_tuple(posesArray(poses), st);
      },
      py::arg("points"), py::arg("goal_yaw"), py::arg("distance_field"), py::arg("params") = SmootherParams(),
      "Eq. 7 smoothing of an (N, 2) float64 polyline against a DistanceField -> ((M, 3) poses, SmoothStats)");
  m.def(
      "simplify_path",
      [](const py::array& points, const DistanceField& df, const SmootherParams& p) {
        const auto pts = pointsFromArray(points);
        const auto v = lockedNoGil(df, [&]() { return PathSmoother(p).simplify(pts, df); });
        py::array_t<double> a({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(2)});
        auto mm = a.mutable_unchecked<2>();
        for (std::size_t i = 0; i < v.size(); ++i) {
          mm(i, 0) = v[i].x();
          mm(i, 1) = v[i].y();
        }
        return a;
      },
      py::arg("points"), py::arg("distance_field"), py::arg("params") = SmootherParams(),
      "Line-of-sight simplification of an (N, 2) polyline (the smoother's step 1)");
}

}  // namespace bindings
}  // namespace orchard_plugins
