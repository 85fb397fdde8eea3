// Bindings of the local planner: the improved DWA (eq. 8-10), its parameters and result, the
// obstacle tracker, the fusion helpers (path projection, sub-goal, re-plan trigger, goal checks)
// and the DWA's motion model (dynamic window, eq. 2).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "call_lock.h"
#include "grid_array.h"
#include "pose_array.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/kinematics.h"
#include "orchard_plugins/obstacle_tracker.h"
#include "orchard_plugins/scan_projection.h"

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {

namespace {
using Origin = std::pair<double, double>;
using Pose3 = std::tuple<double, double, double>;

/// `P.preset(name)` for a parameter struct with `static bool preset(const std::string&, P&)`:
/// the preset's parameters, ValueError for an unknown name.
template <typename P>
P presetOrThrow(const std::string& name) {
  P p;
  if (!P::preset(name, p)) throw py::value_error("unknown preset '" + name + "' (known: improved, traditional)");
  return p;
}

/// An (n, 3) float64 C-contiguous path array (x, y, yaw); (n, 2) gets yaw NaN (taken from the
/// segments). Anything else: ValueError.
py::array_t<double, py::array::c_style> pathArray(const py::object& obj) {
  if (obj.is_none()) return py::array_t<double, py::array::c_style>(std::vector<py::ssize_t>{0, 3});
  py::array a = py::array::ensure(obj);
  if (!a) throw py::value_error("global_path must be an (n, 3) array of (x, y, yaw)");
  if (a.size() == 0) return py::array_t<double, py::array::c_style>(std::vector<py::ssize_t>{0, 3});
  if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 2))
    throw py::value_error("global_path must have shape (n, 3) or (n, 2), got ndim " +
                          std::to_string(a.ndim()));
  if (!(a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u'))
    throw py::value_error("global_path must be numeric");
  auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (a.shape(1) == 3) return f;
  py::array_t<double, py::array::c_style> out(std::vector<py::ssize_t>{a.shape(0), 3});
  auto in = f.unchecked<2>();
  auto o = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    o(i, 0) = in(i, 0);
    o(i, 1) = in(i, 1);
    o(i, 2) = std::nan("");
  }
  return out;
}


const char* threatName(ThreatLevel t) {
  switch (t) {
    case ThreatLevel::kNone: return "none";
    case ThreatLevel::kWarn: return "warn";
    case ThreatLevel::kStop: return "stop";
  }
  return "none";
}

std::vector<Obstacle> obstacleList(const py::object& obj) {
  std::vector<Obstacle> out;
  if (obj.is_none()) return out;
  for (py::handle h : obj) {
    if (!py::isinstance<Obstacle>(h))
      throw py::value_error("obstacles must be Obstacle objects (Obstacle(x, y, vx, vy, radius))");
    out.push_back(h.cast<Obstacle>());
  }
  return out;
}

GridView gridOf(const py::array& costs, double resolution, Origin origin) {
  const GridView g = gridFromArray(costs, resolution, origin, "local_costmap.costs");
  return g;
}
}  // namespace

void defineLocalPlanner(py::module& m) {
  // ---------------------------------------------------------------- kinematics (eq. 2, window)
  py::class_<KinematicLimits>(m, "KinematicLimits", "Speed and acceleration limits")
      .def(py::init<>())
      .def_readwrite("max_vel_x", &KinematicLimits::max_vel_x, "[m/s] forward speed limit")
      .def_readwrite("min_vel_x", &KinematicLimits::min_vel_x, "[m/s] lowest forward speed (negative allows reversing)")
      .def_readwrite("max_vel_theta", &KinematicLimits::max_vel_theta, "[rad/s] |w| limit")
      .def_readwrite("acc_lim_x", &KinematicLimits::acc_lim_x, "[m/s^2] linear acceleration (and deceleration) limit")
      .def_readwrite("acc_lim_theta", &KinematicLimits::acc_lim_theta, "[rad/s^2] angular acceleration limit")
      .def("validate", &KinematicLimits::validate);
  py::class_<DynamicWindow>(m, "DynamicWindow", "Velocity rectangle [v_min, v_max] x [w_min, w_max]")
      .def(py::init<>())
      .def_readwrite("v_min", &DynamicWindow::v_min, "[m/s]")
      .def_readwrite("v_max", &DynamicWindow::v_max, "[m/s]")
      .def_readwrite("w_min", &DynamicWindow::w_min, "[rad/s]")
      .def_readwrite("w_max", &DynamicWindow::w_max, "[rad/s]")
      .def("contains", &DynamicWindow::contains, py::arg("v"), py::arg("w"), py::arg("eps") = 1e-9)
      .def("__repr__", [](const DynamicWindow& d) {
        std::ostringstream s;
        s << "DynamicWindow(v=[" << d.v_min << ", " << d.v_max << "], w=[" << d.w_min << ", " << d.w_max << "])";
        return s.str();
      });
  m.def("dynamic_window", &dynamicWindow, py::arg("v"), py::arg("w"), py::arg("limits"),
        py::arg("period"), "Velocities reachable from (v, w) within `period` [s], clipped to the limits");
  m.def(
      "propagate",
      [](Pose3 p, double v, double w, double dt) {
        const Pose2D q = propagate(Pose2D(std::get<0>(p), std::get<1>(p), std::get<2>(p)), v, w, dt);
        return Pose3(q.x, q.y, q.yaw);
      },
      py::arg("pose"), py::arg("v"), py::arg("w"), py::arg("dt"), "Eq. 2 pose update (one Euler step)");
  m.def("braking_distance", &brakingDistance, py::arg("v"), py::arg("a"), "[m] v^2 / 2a");

  // ---------------------------------------------------------------- fusion
  py::class_<FusionParams>(m, "FusionParams", "Closed-loop parameters (sub-goal, re-plan, goal)")
      .def(py::init<>())
      .def_readwrite("lookahead", &FusionParams::lookahead, "[m] rolling sub-goal distance ahead of the projection")
      .def_readwrite("replan_lateral_error", &FusionParams::replan_lateral_error, "[m] |lateral error| above this asks for a new A* plan")
      .def_readwrite("xy_goal_tolerance", &FusionParams::xy_goal_tolerance, "[m]")
      .def_readwrite("yaw_goal_tolerance", &FusionParams::yaw_goal_tolerance, "[rad]")
      .def_readwrite("projection_back_window", &FusionParams::projection_back_window, "[m] projection search behind the last one")
      .def_readwrite("projection_forward_window", &FusionParams::projection_forward_window, "[m] projection search ahead of the last one")
      .def("validate", &FusionParams::validate);
  py::class_<PathProjection>(m, "PathProjection", "A point projected onto the global path")
      .def_readonly("valid", &PathProjection::valid)
      .def_readonly("segment", &PathProjection::segment)
      .def_readonly("s", &PathProjection::s, "[m] arc length")
      .def_readonly("x", &PathProjection::x, "[m]")
      .def_readonly("y", &PathProjection::y, "[m]")
      .def_readonly("tangent_yaw", &PathProjection::tangent_yaw, "[rad]")
      .def_readonly("lateral_error", &PathProjection::lateral_error, "[m] signed, > 0 left of the path")
      .def_readonly("distance", &PathProjection::distance, "[m]");
  py::class_<PathPoint>(m, "PathPoint", "A point on the path by arc length")
      .def_readonly("x", &PathPoint::x)
      .def_readonly("y", &PathPoint::y)
      .def_readonly("tangent_yaw", &PathPoint::tangent_yaw)
      .def_readonly("s", &PathPoint::s)
      .def("__iter__", [](const PathPoint& p) {
        return py::iter(py::make_tuple(p.x, p.y, p.tangent_yaw));
      });
  py::class_<GlobalPath>(m, "GlobalPath", "A global path with arc lengths (fusion helpers)")
      .def(py::init([](const py::object& poses) {
             auto a = pathArray(poses);
             GlobalPath gp;
             gp.set(a.data(), static_cast<std::size_t>(a.shape(0)));
             return gp;
           }),
           py::arg("poses"))
      .def_property_readonly("length", &GlobalPath::length, "[m]")
      .def("__len__", &GlobalPath::size)
      .def_property_readonly("dropped_poses", &GlobalPath::droppedPoses)
      .def_property_readonly("goal", [](const GlobalPath& g) {
        const Pose2D p = g.goal();
        return Pose3(p.x, p.y, p.yaw);
      })
      .def("project", &GlobalPath::project, py::arg("x"), py::arg("y"), py::arg("s_hint") = -1.0,
           py::arg("back") = 1e9, py::arg("forward") = 1e9)
      .def("at", &GlobalPath::at, py::arg("s"));
  py::class_<RollingSubGoal>(m, "RollingSubGoal", "Sub-goal `lookahead` ahead of the projection, never moving back")
      .def(py::init<>())
      .def("reset", &RollingSubGoal::reset)
      .def("update", &RollingSubGoal::update, py::arg("path"), py::arg("projection"), py::arg("lookahead"))
      .def_property_readonly("s", &RollingSubGoal::s);
  m.def(
      "replan_needed",
      [](const PathProjection& p, double threshold) {
        FusionParams f;
        f.replan_lateral_error = threshold;
        return replanNeeded(p, f);
      },
      py::arg("projection"), py::arg("replan_lateral_error") = FusionParams().replan_lateral_error);
  m.def(
      "goal_reached",
      [](Pose3 p, Pose3 g, double xy, double yaw) {
        return goalReached(Pose2D(std::get<0>(p), std::get<1>(p), std::get<2>(p)),
                           Pose2D(std::get<0>(g), std::get<1>(g), std::get<2>(g)), xy, yaw);
      },
      py::arg("pose"), py::arg("goal"), py::arg("xy_goal_tolerance") = FusionParams().xy_goal_tolerance,
      py::arg("yaw_goal_tolerance") = FusionParams().yaw_goal_tolerance);

  // ---------------------------------------------------------------- obstacles and tracker
  m.def(
      "beam_poses",
      [](Pose3 first, Pose3 last, int n) {
        return posesArray(beamPoses(Pose2D(std::get<0>(first), std::get<1>(first), std::get<2>(first)),
                                    Pose2D(std::get<0>(last), std::get<1>(last), std::get<2>(last)), n));
      },
      py::arg("first"), py::arg("last"), py::arg("n"),
      "(n, 3) laser poses of a scan's beams, interpolated from the first beam's to the last's "
      "(x, y linearly, the yaw along the shorter arc), as laser_geometry's high-fidelity projection");
  py::class_<Obstacle>(m, "Obstacle", "A disc obstacle with a constant velocity (map frame)")
      .def(py::init<>())
      .def(py::init<double, double, double, double, double>(), py::arg("x"), py::arg("y"),
           py::arg("vx") = Obstacle().vx, py::arg("vy") = Obstacle().vy, py::arg("radius") = Obstacle().radius)
      .def_readwrite("id", &Obstacle::id)
      .def_readwrite("x", &Obstacle::x, "[m]")
      .def_readwrite("y", &Obstacle::y, "[m]")
      .def_readwrite("vx", &Obstacle::vx, "[m/s]")
      .def_readwrite("vy", &Obstacle::vy, "[m/s]")
      .def_readwrite("radius", &Obstacle::radius, "[m]")
      .def_readwrite("age", &Obstacle::age, "[s]")
      .def_readwrite("hits", &Obstacle::hits)
      .def_readwrite("covariance", &Obstacle::covariance, "4x4 covariance of (x, y, vx, vy)")
      .def_readwrite("standing", &Obstacle::standing, "the tracker's standing test holds it standing (lane choice and blocked-path tests ignore its velocity)")
      .def_readwrite("walked", &Obstacle::walked, "the tracker has seen it walk (moving_displacement from where its track was born; a person who stops stays one): the DWA keeps min_person_clearance to it while approaching, standing or not")
      .def_property_readonly("speed", [](const Obstacle& o) { return std::hypot(o.vx, o.vy); })
      .def("__repr__", [](const Obstacle& o) {
        std::ostringstream s;
        s << "Obstacle(id=" << o.id << ", x=" << o.x << ", y=" << o.y << ", vx=" << o.vx
          << ", vy=" << o.vy << ", radius=" << o.radius << ", age=" << o.age << ")";
        return s.str();
      });
  py::class_<ObstacleTrackerParams>(m, "ObstacleTrackerParams", "Obstacle tracker parameters")
      .def(py::init<>())
      .def_readwrite("range_min", &ObstacleTrackerParams::range_min, "[m] shorter returns are ignored (RPLIDAR A1)")
      .def_readwrite("range_max", &ObstacleTrackerParams::range_max, "[m] longer returns are ignored")
      .def_readwrite("static_margin", &ObstacleTrackerParams::static_margin, "[m] points this close to a mapped obstacle are dropped")
      .def_readwrite("range_noise_ratio", &ObstacleTrackerParams::range_noise_ratio, "[-] 1-sigma range noise as a fraction of the range")
      .def_readwrite("range_noise_min", &ObstacleTrackerParams::range_noise_min, "[m] lower bound of that sigma")
      .def_readwrite("breakpoint_lambda", &ObstacleTrackerParams::breakpoint_lambda, "[rad] adaptive breakpoint angle (Borges-Aldon), 10 deg")
      .def_readwrite("breakpoint_max_distance", &ObstacleTrackerParams::breakpoint_max_distance, "[m] points farther apart are never one object")
      .def_readwrite("min_cluster_points", &ObstacleTrackerParams::min_cluster_points, "clusters with fewer points are noise")
      .def_readwrite("max_cluster_radius", &ObstacleTrackerParams::max_cluster_radius, "[m] wider clusters (walls, hedges) are not tracked")
      .def_readwrite("min_radius", &ObstacleTrackerParams::min_radius, "[m] lower bound of the reported radius")
      .def_readwrite("gate_chi2", &ObstacleTrackerParams::gate_chi2, "Mahalanobis^2 gate (2 dof; 13.8 = 99.9%)")
      .def_readwrite("gate_max_distance", &ObstacleTrackerParams::gate_max_distance, "[m] Euclidean gate on top of the Mahalanobis one")
      .def_readwrite("process_accel_noise", &ObstacleTrackerParams::process_accel_noise, "[m/s^2] white-acceleration sigma of the CV model")
      .def_readwrite("measurement_noise", &ObstacleTrackerParams::measurement_noise, "[m] 1-sigma of a cluster centre")
      .def_readwrite("initial_velocity_sigma", &ObstacleTrackerParams::initial_velocity_sigma, "[m/s] velocity sigma of a new track")
      .def_readwrite("birth_hits", &ObstacleTrackerParams::birth_hits, "associations before a track is reported")
      .def_readwrite("death_misses", &ObstacleTrackerParams::death_misses, "consecutive scans without association before deletion")
      .def_readwrite("max_dt", &ObstacleTrackerParams::max_dt, "[s] a longer gap between scans restarts all tracks")
      .def_readwrite("bearing_noise_beams", &ObstacleTrackerParams::bearing_noise_beams, "[beams] 1-sigma of a cluster centre across the beam, in beam spacings at its range; 0: isotropic")
      .def_readwrite("use_standing_test", &ObstacleTrackerParams::use_standing_test, "classify tracks standing / moving (Obstacle.standing)")
      .def_readwrite("moving_min_age", &ObstacleTrackerParams::moving_min_age, "[s] a younger track moves only by its displacement")
      .def_readwrite("moving_speed_on", &ObstacleTrackerParams::moving_speed_on, "[m/s] an older standing track this fast ...")
      .def_readwrite("moving_confirm_scans", &ObstacleTrackerParams::moving_confirm_scans, "... in this many consecutive updates is moving")
      .def_readwrite("moving_displacement", &ObstacleTrackerParams::moving_displacement, "[m] a standing track this far from where it stands is moving")
      .def_readwrite("standing_anchor_time", &ObstacleTrackerParams::standing_anchor_time, "[s] time constant of where it stands (mean position)")
      .def_readwrite("standing_speed_off", &ObstacleTrackerParams::standing_speed_off, "[m/s] a moving track slower than this ...")
      .def_readwrite("standing_time", &ObstacleTrackerParams::standing_time, "[s] ... for this long is standing again")
      .def_readwrite("rebirth_time", &ObstacleTrackerParams::rebirth_time, "[s] how long a lost moving track is remembered (0: off)")
      .def_readwrite("rebirth_distance", &ObstacleTrackerParams::rebirth_distance, "[m] a birth, or an unmatched cluster of a confirmed track that missed, this close to its prediction is it")
      .def_readwrite("use_restart", &ObstacleTrackerParams::use_restart, "a confirmed track that missed restarts from an unmatched cluster within rebirth_distance (off: traditional)")
      .def("validate", &ObstacleTrackerParams::validate)
      .def_static("preset", &presetOrThrow<ObstacleTrackerParams>, py::arg("name"));
  py::class_<TrackerResult>(m, "TrackerResult", "Result of one tracker update")
      .def_property_readonly("status", [](const TrackerResult& r) { return trackerStatusName(r.status); })
      .def_readonly("reason", &TrackerResult::reason)
      .def_readonly("tracks", &TrackerResult::tracks)
      .def_readonly("n_points", &TrackerResult::n_points)
      .def_readonly("n_dynamic_points", &TrackerResult::n_dynamic_points)
      .def_readonly("n_clusters", &TrackerResult::n_clusters)
      .def_readonly("n_tentative", &TrackerResult::n_tentative)
      .def_readonly("n_restarts", &TrackerResult::n_restarts)
      .def_readonly("compute_ms", &TrackerResult::compute_ms);
  py::class_<ObstacleTracker>(m, "ObstacleTracker", "Laser scan -> constant-velocity obstacle tracks")
      .def(py::init<const ObstacleTrackerParams&>(), py::arg("params") = ObstacleTrackerParams())
      .def_property_readonly("params", lockedMethod(&ObstacleTracker::params))
      .def("set_params", lockedMethod(&ObstacleTracker::setParams), py::arg("params"))
      .def("reset", lockedMethod(&ObstacleTracker::reset))
      .def(
          "update",
          [](ObstacleTracker& self, const py::object& ranges_obj, double angle_min,
             double angle_increment, const py::object& sensor_pose, double stamp, const py::object& static_costs,
             double resolution, Origin origin) {
            auto ranges = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(ranges_obj);
            if (!ranges || ranges.ndim() != 1)
              throw py::value_error("ranges must be a 1-D array of numbers");
            const auto n = static_cast<std::size_t>(ranges.shape(0));
            // One pose (x, y, yaw), or one per beam: an (N, 3) array for the N ranges.
            std::vector<Pose2D> beams;
            Pose2D sp;
            auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(sensor_pose);
            if (arr && arr.ndim() == 2) {
              if (arr.shape(1) != 3 || static_cast<std::size_t>(arr.shape(0)) != n)
                throw py::value_error("sensor_pose must be (x, y, yaw) or an (N, 3) array of one pose per "
                                      "beam for the N ranges");
              auto a = arr.unchecked<2>();
              beams.reserve(n);
              for (std::size_t i = 0; i < n; ++i) beams.emplace_back(a(i, 0), a(i, 1), a(i, 2));
            } else {
              const Pose3 p = sensor_pose.cast<Pose3>();
              sp = Pose2D(std::get<0>(p), std::get<1>(p), std::get<2>(p));
            }
            GridView g;
            py::array costs;
            if (!static_costs.is_none()) {
              costs = py::array::ensure(static_costs);
              if (!costs) throw py::value_error("static costs must be a uint8 array");
              g = gridFromArray(costs, resolution, origin, "static_costmap.costs");
            }
            return lockedNoGil(self, [&]() {
              if (!beams.empty())
                return self.update(ranges.data(), static_cast<int>(n), angle_min, angle_increment,
                                   beams.data(), stamp, g);
              return self.update(ranges.data(), static_cast<int>(n), angle_min, angle_increment, sp, stamp, g);
            });
          },
          py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"), py::arg("sensor_pose"),
          py::arg("stamp"), py::arg("static_costs") = py::none(), py::arg("resolution") = GridView().resolution,
          py::arg("origin") = Origin(0.0, 0.0),
          "One scan, from one sensor pose (x, y, yaw) or one per beam ((N, 3)). Thread-safe: concurrent updates of one tracker run one after the other (in "
          "whatever order the threads get there); separate trackers run in parallel.");

  // ---------------------------------------------------------------- improved DWA
  py::class_<DWAParams>(m, "DWAParams", "Every parameter of the (improved) DWA")
      .def(py::init<>())
      .def_readwrite("max_vel_x", &DWAParams::max_vel_x, "[m/s] hardware forward speed limit")
      .def_readwrite("min_vel_x", &DWAParams::min_vel_x, "[m/s] lowest forward speed (< 0 allows reversing)")
      .def_readwrite("max_vel_theta", &DWAParams::max_vel_theta, "[rad/s] |w| limit")
      .def_readwrite("acc_lim_x", &DWAParams::acc_lim_x, "[m/s^2]")
      .def_readwrite("acc_lim_theta", &DWAParams::acc_lim_theta, "[rad/s^2]")
      .def_readwrite("target_vel_x", &DWAParams::target_vel_x, "[m/s] operating speed: normal samples are capped to it")
      .def_readwrite("footprint_length", &DWAParams::footprint_length, "[m] rectangle along x, centred on base_link")
      .def_readwrite("footprint_width", &DWAParams::footprint_width, "[m] rectangle along y")
      .def_readwrite("footprint_padding", &DWAParams::footprint_padding, "[m] added on every side")
      .def_readwrite("unwedge_depth", &DWAParams::unwedge_depth, "[m] wedged inside the padding (at most this deep), the robot may take a rollout whose clearance only grows (0: off)")
      .def_readwrite("min_trunk_clearance", &DWAParams::min_trunk_clearance,
                     "[m] hard floor to lethal cells and standing tracks: a rollout whose footprint comes closer (or within the padding) is rejected (0: the padding alone; traditional preset 0)")
      .def_readwrite("min_person_clearance", &DWAParams::min_person_clearance,
                     "[m] hard floor to a moving track while the robot approaches it; a stopped robot a track keeps closing on backs away when min_vel_x < 0 (0: off; traditional preset 0)")
      .def_readwrite("footprint_circle_spacing", &DWAParams::footprint_circle_spacing, "[m] pitch of the covering circles")
      .def_readwrite("vx_samples", &DWAParams::vx_samples, "linear velocity samples of the window")
      .def_readwrite("vth_samples", &DWAParams::vth_samples, "angular velocity samples of the window")
      .def_readwrite("sim_time", &DWAParams::sim_time, "[s] rollout horizon")
      .def_readwrite("sim_granularity", &DWAParams::sim_granularity, "[s] rollout time step (dwa_local_planner: a distance)")
      .def_readwrite("controller_period", &DWAParams::controller_period, "[s] control period (dynamic window, timers)")
      .def_readwrite("publish_samples", &DWAParams::publish_samples, "keep every sample (and score all fully) for display")
      .def_readwrite("xy_goal_tolerance", &DWAParams::xy_goal_tolerance, "[m]")
      .def_readwrite("yaw_goal_tolerance", &DWAParams::yaw_goal_tolerance, "[rad]")
      .def_readwrite("heading_weight", &DWAParams::heading_weight, "[-] heading to the (sub-)goal")
      .def_readwrite("clearance_weight", &DWAParams::clearance_weight, "[-] clearance (eq. 8 dist / eq. 9)")
      .def_readwrite("velocity_weight", &DWAParams::velocity_weight, "[-] speed toward target_vel_x")
      .def_readwrite("path_distance_weight", &DWAParams::path_distance_weight, "improved only (use_path_alignment)")
      .def_readwrite("path_alignment_weight", &DWAParams::path_alignment_weight, "improved only (use_path_alignment)")
      .def_readwrite("escape_heading_weight", &DWAParams::escape_heading_weight, "global heading weight of the escape candidates")
      .def_readwrite("clearance_cap", &DWAParams::clearance_cap, "[m] traditional clearance range (cost 0 beyond)")
      .def_readwrite("conflict_angle", &DWAParams::conflict_angle, "[rad] eq. 9 forward cone half-angle (30 deg)")
      .def_readwrite("forward_clearance", &DWAParams::forward_clearance, "[m] eq. 9 forward range at zero closing speed")
      .def_readwrite("closing_gain", &DWAParams::closing_gain, "[s] eq. 9 extra forward range per m/s of closing speed")
      .def_readwrite("lateral_clearance", &DWAParams::lateral_clearance, "[m] eq. 9 tolerant range of lateral obstacles")
      .def_readwrite("path_distance_scale", &DWAParams::path_distance_scale, "[m] path distance at which its cost saturates")
      .def_readwrite("lookahead", &DWAParams::lookahead, "[m] rolling sub-goal ahead of the projection")
      .def_readwrite("replan_lateral_error", &DWAParams::replan_lateral_error, "[m] re-plan trigger")
      .def_readwrite("local_goal_margin", &DWAParams::local_goal_margin, "[m] traditional local goal: last path point this far inside the window")
      .def_readwrite("threat_alpha", &DWAParams::threat_alpha, "[-] alpha_t")
      .def_readwrite("threat_warn_on", &DWAParams::threat_warn_on, "[1/s] T above this: warn (speed cap)")
      .def_readwrite("threat_warn_off", &DWAParams::threat_warn_off, "[1/s] T below this: back to normal")
      .def_readwrite("threat_stop_on", &DWAParams::threat_stop_on, "[1/s] T above this: emergency stop")
      .def_readwrite("threat_stop_off", &DWAParams::threat_stop_off, "[1/s] T below this: stop -> warn")
      .def_readwrite("threat_hold_time", &DWAParams::threat_hold_time, "[s] minimum time in a raised mode before lowering")
      .def_readwrite("threat_range", &DWAParams::threat_range, "[m] obstacles farther ahead are not threats")
      .def_readwrite("threat_horizon", &DWAParams::threat_horizon, "[s] collision-course look-ahead")
      .def_readwrite("threat_min_lateral", &DWAParams::threat_min_lateral, "[m] floor of |d_lat| in eq. 10")
      .def_readwrite("warn_speed_ratio", &DWAParams::warn_speed_ratio, "[-] warn caps v at this times target_vel_x")
      .def_readwrite("emergency_decel", &DWAParams::emergency_decel, "[m/s^2] braking of an emergency stop (where a stop ends)")
      .def_readwrite("obstacle_margin", &DWAParams::obstacle_margin, "[m] added to a moving track's radius (size / velocity error)")
      .def_readwrite("moving_speed_min", &DWAParams::moving_speed_min, "[m/s] slower tracks count as standing for the terminal check")
      .def_readwrite("prediction_margin_rate", &DWAParams::prediction_margin_rate, "[m/s] growth of that margin with the prediction time (velocity error)")
      .def_readwrite("lane_horizon", &DWAParams::lane_horizon, "[s] an oncoming track meeting the robot within this shifts the reference aside")
      .def_readwrite("lane_margin", &DWAParams::lane_margin, "[m] wanted gap between the footprint's side and the oncoming track's disc")
      .def_readwrite("lane_max_offset", &DWAParams::lane_max_offset, "[m] largest sideways shift of the reference")
      .def_readwrite("lane_min_travel", &DWAParams::lane_min_travel,
                     "[m] an oncoming track shifts the reference only after coming this far toward the robot since first seen (0: its velocity alone)")
      .def_readwrite("lane_standing_gap", &DWAParams::lane_standing_gap,
                     "[m] wanted gap between the footprint's side and a standing track's disc beside the path (0: off)")
      .def_readwrite("lane_standing_distance", &DWAParams::lane_standing_distance,
                     "[m] standing tracks at most this far ahead along the path are given that room")
      .def_readwrite("lane_standing_static_gap", &DWAParams::lane_standing_static_gap,
                     "[m] that shift keeps the footprint's side this far from lethal cells")
      .def_readwrite("escape_no_progress_time", &DWAParams::escape_no_progress_time, "[s] without progress before escaping")
      .def_readwrite("escape_progress_distance", &DWAParams::escape_progress_distance, "[m] path progress that counts")
      .def_readwrite("escape_braking_distance", &DWAParams::escape_braking_distance, "[m] max braking distance of the escape velocity")
      .def_readwrite("escape_min_vel", &DWAParams::escape_min_vel, "[m/s] escape velocity floor")
      .def_readwrite("escape_hold_time", &DWAParams::escape_hold_time, "[s] escape lasts at least this long")
      .def_readwrite("rotate_heading_threshold", &DWAParams::rotate_heading_threshold, "[rad] heading error to the path that starts it")
      .def_readwrite("rotate_exit_threshold", &DWAParams::rotate_exit_threshold, "[rad] heading error that ends it")
      .def_readwrite("use_rolling_subgoal", &DWAParams::use_rolling_subgoal, "heading to the rolling sub-goal (else local goal at window end)")
      .def_readwrite("use_path_alignment", &DWAParams::use_path_alignment, "path distance + path-tangent alignment critics")
      .def_readwrite("use_conflict_cone", &DWAParams::use_conflict_cone, "eq. 9 clearance")
      .def_readwrite("use_lateral_braking", &DWAParams::use_lateral_braking, "eq. 10 warn / stop")
      .def_readwrite("use_window_expansion", &DWAParams::use_window_expansion, "escape velocity candidates")
      .def_readwrite("use_rotate_in_place", &DWAParams::use_rotate_in_place, "turn on the spot when the heading error is large")
      .def_readwrite("use_replan_trigger", &DWAParams::use_replan_trigger, "report re-plan on lateral error or a blocked path")
      .def_readwrite("use_terminal_check", &DWAParams::use_terminal_check, "a rollout must end where braking or driving on is clear of moving tracks")
      .def_readwrite("use_pass_ahead", &DWAParams::use_pass_ahead, "accelerating candidates when no constant-speed sample is admissible")
      .def_readwrite("use_lane_choice", &DWAParams::use_lane_choice, "shift the reference away from an oncoming track's corridor")
      .def("validate", &DWAParams::validate, "Empty string when consistent, else the problems")
      .def_static("preset", &presetOrThrow<DWAParams>, py::arg("name"));
  py::class_<DWAResult>(m, "DWAResult", "One DWA cycle: command, mode, trajectory, scores")
      .def_readonly("v", &DWAResult::v, "[m/s]")
      .def_readonly("w", &DWAResult::w, "[rad/s]")
      .def_property_readonly("mode", [](const DWAResult& r) { return dwaModeName(r.mode); })
      .def_readonly("reason", &DWAResult::reason)
      .def_property_readonly("trajectory", [](const DWAResult& r) { return posesArray(r.trajectory); },
                             "(N, 3) chosen rollout, current pose first")
      .def_property_readonly("scores",
                             [](const DWAResult& r) {
                               py::dict d;
                               for (const ScoreTerm& t : r.scores) d[t.name] = t.weighted;
                               if (!r.scores.empty()) d["total"] = r.total_cost;
                               return d;
                             },
                             "weighted cost of every term of the chosen trajectory, and 'total'")
      .def_property_readonly("raw_scores",
                             [](const DWAResult& r) {
                               py::dict d;
                               for (const ScoreTerm& t : r.scores) d[t.name] = t.cost;
                               return d;
                             },
                             "normalised cost [0, 1] of every term")
      .def_readonly("total_cost", &DWAResult::total_cost)
      .def_readonly("compute_ms", &DWAResult::compute_ms, "[ms]")
      .def_readonly("lateral_error", &DWAResult::lateral_error, "[m] signed")
      .def_property_readonly("sub_goal", [](const DWAResult& r) {
        return Pose3(r.sub_goal.x, r.sub_goal.y, r.sub_goal.tangent_yaw);
      })
      .def_readonly("replan_needed", &DWAResult::replan_needed)
      .def_readonly("threat", &DWAResult::threat, "[1/s] eq. 10")
      .def_readonly("threat_obstacle", &DWAResult::threat_obstacle)
      .def_property_readonly("threat_level", [](const DWAResult& r) { return threatName(r.threat_level); })
      .def_readonly("escape_active", &DWAResult::escape_active)
      .def_readonly("escape_velocity", &DWAResult::escape_velocity, "[m/s]")
      .def_readonly("min_clearance", &DWAResult::min_clearance, "[m]")
      .def_readonly("window", &DWAResult::window)
      .def_readonly("n_samples", &DWAResult::n_samples)
      .def_readonly("n_admissible", &DWAResult::n_admissible)
      .def_readonly("n_rejected", &DWAResult::n_rejected)
      .def_readonly("n_pruned", &DWAResult::n_pruned)
      .def_property_readonly("samples",
                             [](const DWAResult& r) {
                               const py::ssize_t steps = r.steps > 0 ? r.steps : 1;
                               const py::ssize_t n = static_cast<py::ssize_t>(r.samples.size()) / steps;
                               py::array_t<double> a(std::vector<py::ssize_t>{n, steps, 3});
                               auto m = a.mutable_unchecked<3>();
                               for (py::ssize_t i = 0; i < n; ++i)
                                 for (py::ssize_t k = 0; k < steps; ++k) {
                                   const TrajPose& p = r.samples[i * steps + k];
                                   m(i, k, 0) = p.x;
                                   m(i, k, 1) = p.y;
                                   m(i, k, 2) = p.yaw;
                                 }
                               return a;
                             },
                             "(n_samples, steps, 3) every rollout (publish_samples only)")
      .def_property_readonly("sample_costs",
                             [](const DWAResult& r) {
                               py::array_t<double> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(r.sample_costs.size())});
                               std::copy(r.sample_costs.begin(), r.sample_costs.end(), a.mutable_data());
                               return a;
                             },
                             "total cost of every sample, -1 = rejected (publish_samples only)")
      .def("__repr__", [](const DWAResult& r) {
        std::ostringstream s;
        s << "DWAResult(v=" << r.v << ", w=" << r.w << ", mode=" << dwaModeName(r.mode)
          << ", compute_ms=" << r.compute_ms << ")";
        return s.str();
      });
  py::class_<ImprovedDWA>(m, "ImprovedDWA", "The improved DWA local planner (C++ core)")
      .def(py::init([](const DWAParams& p) {
             const std::string err = p.validate();
             if (!err.empty()) throw py::value_error("invalid DWA parameters: " + err);
             return new ImprovedDWA(p);
           }),
           py::arg("params") = DWAParams())
      .def_property_readonly("params", lockedMethod(&ImprovedDWA::params))
      .def(
          "set_params",
          [](ImprovedDWA& self, const DWAParams& p) {
            const std::string err = p.validate();
            if (!err.empty()) throw py::value_error("invalid DWA parameters: " + err);
            lockedNoGil(self, [&]() { self.setParams(p); });
          },
          py::arg("params"))
      .def("reset", lockedMethod(&ImprovedDWA::reset), "Clears hysteresis, progress, rotation and sub-goal state")
      .def(
          "set_footprint",
          [](ImprovedDWA& self, const std::vector<std::pair<double, double>>& polygon, double radius) {
            const std::string err = self.setFootprint(polygon, radius);
            if (!err.empty()) throw py::value_error("invalid footprint: " + err);
          },
          py::arg("polygon") = std::vector<std::pair<double, double>>(), py::arg("radius") = Footprint().radius,
          "Robot outline instead of the footprint_length x footprint_width rectangle (a polygon, "
          "convex or not, or radius > 0: a circle; neither: the rectangle again)")
      .def_property_readonly("footprint", &ImprovedDWA::footprint, "the Footprint the rollouts are checked with")
      .def(
          "compute",
          [](ImprovedDWA& self, const py::array& costs, double resolution, Origin origin, Pose3 pose,
             std::pair<double, double> velocity, const py::object& global_path,
             const py::object& obstacles) {
            const GridView g = gridOf(costs, resolution, origin);
            auto path = pathArray(global_path);
            const std::vector<Obstacle> obs = obstacleList(obstacles);
            const Pose2D p(std::get<0>(pose), std::get<1>(pose), std::get<2>(pose));
            DWAResult out;
            {
              py::gil_scoped_release nogil;
              std::lock_guard<std::mutex> lock(self.callMutex());
              self.compute(g, p, velocity.first, velocity.second, path.data(),
                           static_cast<std::size_t>(path.shape(0)), obs, out);
            }
            return out;
          },
          py::arg("costs"), py::arg("resolution"), py::arg("origin"), py::arg("pose"),
          py::arg("velocity"), py::arg("global_path"), py::arg("obstacles") = py::none(),
          "One control cycle. Thread-safe: concurrent calls on one planner run one after the "
          "other, each a whole cycle (its state, e.g. the threat hysteresis, then follows the "
          "order the threads get there); separate planners run in parallel.")
      .def(
          "lateral_threat",
          [](const ImprovedDWA& self, Pose3 pose, double v, const Obstacle& o) {
            const Pose2D p(std::get<0>(pose), std::get<1>(pose), std::get<2>(pose));
            return lockedNoGil(self, [&]() { return self.lateralThreat(p, v, o); });
          },
          py::arg("pose"), py::arg("v"), py::arg("obstacle"), "Eq. 10 T of one obstacle [1/s]")
      .def("escape_velocity", lockedMethod(&ImprovedDWA::escapeVelocity), py::arg("remaining_path"), "[m/s]");
}

}  // namespace bindings
}  // namespace orchard_plugins
