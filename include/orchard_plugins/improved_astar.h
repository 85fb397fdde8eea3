// Improved A* global planner on a costmap grid (paper eq. 5-6) with eq. 7 smoothing.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "orchard_plugins/call_mutex.h"
#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/path_check.h"
#include "orchard_plugins/grid.h"
#include "orchard_plugins/path_smoother.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// Heuristic of the search (h in eq. 5), in metres.
enum class Heuristic : std::uint8_t {
  kOctile = 0,     ///< exact on an empty 8-connected grid (default)
  kEuclidean = 1,  ///< admissible, weaker
  kZero = 2,       ///< h = 0: Dijkstra
};

/// Parameters of ImprovedAStar. Eq. 5: f = l1 * g + l2 * h + l3 * P, with P (eq. 6) accumulated
/// along the path: each step of length s to a cell at clearance d adds s * (l1 + l3 * P(d)) to the
/// cost, P(d) = exp(alpha * (r_safe - d)) for d < r_safe, else 0; h is the heuristic length.
///
/// Defaults (see docs/global_planner.md for the measurements behind them):
/// l1 = l2 = 1 keeps the heuristic admissible and consistent, so the search is optimal for the
/// penalised cost; l3 = 1 makes a metre driven just inside r_safe cost at least twice a metre
/// outside, enough to buy the few-centimetre detours an orchard lattice needs to keep r_safe;
/// alpha = 10 /m makes the penalty grow by e per 0.1 m closer (4.5x at 0.25 m from a trunk cell).
struct AStarParams {
  double l1 = 1.0;                ///< [-] weight of the path length g (> 0)
  double l2 = 1.0;                ///< [-] weight of the heuristic h (>= 0; > l1 trades optimality for speed)
  double l3 = 1.0;                ///< [1/m of path] weight of the clearance penalty P; 0 = traditional A*
  double alpha = 10.0;            ///< [1/m] growth rate of P inside r_safe (eq. 6)
  double r_safe = 0.4;            ///< [m] safety distance of eq. 6 (paper default)
  double inscribed_radius = 0.33; ///< [m] hard constraint: cells with d < this are never on a path
                                  ///< (half width 0.25 + 0.05 to every surface + a lidar cell's spread)
  /// [m] the trunk floor where room exists: the search first keeps d >= inscribed_radius + this
  /// (the footprint's side this much farther from every lethal cell); when no path does, it plans
  /// on inscribed_radius alone and its message says so. 0: inscribed_radius alone (traditional)
  double min_trunk_clearance = 0.10;
  double path_check_clearance = 0.3;  ///< [m] blocked-path test (checkPath): a remaining path point
                                      ///< closer than this to a lethal cell makes the path blocked;
                                      ///< 0 = off (only lethal cells on the path, the old test)
  bool allow_unknown = true;      ///< unknown (255) cells are traversable (as move_base's global_planner)
  bool allow_inscribed = false;   ///< cells of cost INSCRIBED (253) may be on a path (search and
                                  ///< smoothing); false: no pose on a cell >= 253 (but a start there
                                  ///< is left by the escape chain)
  double default_tolerance = 0.0; ///< [m] move_base's: plan to the nearest reachable free cell within it
  /// Side of the straight start-goal line a detour should take: +1 left, -1 right (REP 103: y to
  /// the left of the way forward), 0 either (the cheaper). A weeding tool on one side weeds the
  /// row beside an object only when the robot passes it on the tool's side; where the footprint
  /// does not fit there, the other side is still taken (the preference is a cost, not a rule).
  int keep_side = 0;
  /// [1/m] its weight: a step at lateral offset e on the other side costs keep_side_weight *
  /// min(e, 1 m) more per metre, so a 0.6 m detour there costs 0.6 * weight more per metre; the
  /// default 5 outweighs the clearance penalty of any gap the footprint fits through (at most
  /// l3 * exp(alpha * (r_safe - inscribed_radius)) = 2 per metre). A goal within default_tolerance
  /// prefers free cells on the kept side in the same way.
  double keep_side_weight = 5.0;
  /// [m] how far the kept side reaches: a step farther than this from the line on the kept side
  /// costs as one on the other side at the same offset. A detour through the tree row beside a
  /// pass into the next alley is on the kept side but weeds nothing; with the band short of the
  /// row the other side of the object wins when the gap on the kept side is closed.
  double keep_side_band = 0.8;
  bool escape_start = true;       ///< a start cell that is not traversable but not lethal (inscribed,
                                  ///< d < inscribed_radius) is left along non-decreasing clearance
  Heuristic heuristic = Heuristic::kOctile;  ///< h of eq. 5
  int lethal_cost = cost::kLethal;           ///< [cost] cells with cost >= this are obstacles (1..254)
  std::int64_t max_expansions = 0;           ///< [-] safety cap on expansions; 0 = none (each cell once)
  bool smooth = true;             ///< eq. 7 smoothing of the cell path; false = cell centres
  double resample_step = 0.0;     ///< [m] smoothed pose spacing; 0 = one grid resolution, else >= 0.001
  double corner_fraction = 0.5;   ///< [-] smoother: share (0, 0.5] of a segment a corner may use
  double max_corner_cut = 1.0;    ///< [m] smoother: farthest a curve may start before its corner

  /// Empty when usable, else every problem found.
  std::string validate() const;
  /// Named parameter sets: "improved" (the defaults) and "traditional" (l3 = 0, no smoothing:
  /// the paper's baseline A*). Throws std::invalid_argument for another name.
  static AStarParams preset(const std::string& name);
  /// The smoother parameters these planner parameters imply.
  SmootherParams smootherParams() const;
};

/// Eq. 6: the clearance penalty of a cell at clearance d [m], P(d) = exp(alpha (r_safe - d))
/// inside the safety distance (d < r_safe), else 0. One definition for the search and for what
/// shows it (the A* plugin's clearance grid). T is float in the search, so that r_safe - d is
/// taken in the distance field's precision as it always was, and double elsewhere.
template <typename T>
inline double clearancePenalty(double alpha, T r_safe, T d) {
  return d < r_safe ? std::exp(alpha * (r_safe - d)) : 0.0;
}

/// Why a plan failed (or kOk).
enum class PlanStatus : std::uint8_t {
  kOk = 0,
  kInvalidMap,         ///< null data or a non-finite origin
  kEmptyMap,           ///< zero width or height
  kInvalidResolution,  ///< resolution not finite or <= 0
  kNonFiniteStart,     ///< NaN or infinite start pose
  kNonFiniteGoal,      ///< NaN or infinite goal pose
  kStartOffMap,
  kGoalOffMap,
  kStartOccupied,      ///< start cell lethal or unknown-not-allowed (or not traversable and !escape_start)
  kGoalOccupied,       ///< goal cell not traversable and no free cell within default_tolerance
  kNoPath,             ///< the goal (and every cell within tolerance) is unreachable
  kExpansionLimit,     ///< max_expansions reached
  kInvalidParams,      ///< AStarParams::validate() failed
};
/// snake_case name of a status ("goal_occupied"), as the Python PlanningError reports it.
const char* planStatusName(PlanStatus s);

/// Outcome of ImprovedAStar::plan().
struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidParams;
  std::string message;            ///< human-readable reason (also on success: notes like tolerance)
  std::vector<Pose2D> poses;      ///< path in the grid's world frame, start first, goal yaw last
  double length = 0.0;            ///< [m] polyline length of poses
  double min_clearance = 0.0;     ///< [m] min distance-field value at the poses (+inf: no obstacle)
  std::int64_t expansions = 0;    ///< cells expanded (closed) by the search
  std::size_t raw_cells = 0;      ///< cells on the searched path
  bool goal_adjusted = false;     ///< the goal cell was replaced within default_tolerance
  bool start_escaped = false;     ///< the start was not traversable and the path leaves it outward
  bool distance_field_cached = false;  ///< the distance field was reused unchanged
  double compute_ms = 0.0;        ///< [ms] whole plan() call
  double distance_field_ms = 0.0; ///< [ms] distance field update (hash, and EDT when not cached)
  double search_ms = 0.0;         ///< [ms] A* search and path extraction
  double smooth_ms = 0.0;         ///< [ms] simplification, smoothing, resampling
  SmoothStats smoothing;          ///< smoother counts
  bool ok() const { return status == PlanStatus::kOk; }
};

/// 8-connected A* over a GridView with the eq. 6 clearance penalty, the inscribed hard
/// constraint, no corner cutting past blocked cells, and deterministic tie-breaking (lower f,
/// then lower h, then lower cell index; f carries h * (1 + 1e-6) so that equal-cost paths
/// resolve toward the goal). Buffers: the distance field (float), g (double) and a state byte
/// (parent direction + flags) per cell, plus the binary-heap open list: 13 bytes per cell.
/// The distance field is cached between calls while the map is unchanged.
class ImprovedAStar {
 public:
  /// The per-object lock of a caller sharing this object between threads (see call_mutex.h);
  /// the Python bindings hold it for every call. Separate objects never contend.
  std::mutex& callMutex() const { return call_mutex_.m; }
  explicit ImprovedAStar(const AStarParams& params = AStarParams());
  const AStarParams& params() const { return params_; }
  /// New parameters; the distance field is kept unless lethal_cost changes.
  void setParams(const AStarParams& params);

  /// Plans from start to goal (world frame of `grid`). Never throws for bad input: the status
  /// says what was wrong.
  PlanResult plan(const GridView& grid, const Pose2D& start, const Pose2D& goal);

  /// Would this planner still make `path` on `grid`? checkPathClearance() of the stretch
  /// [skip, skip + distance] m after the pose nearest to (x, y), against path_check_clearance
  /// (a little below inscribed_radius, so that a fresh plan is not blocked at once), or, with
  /// path_check_clearance 0, only points on a lethal cell. The distance field is updated as
  /// plan() does (cached while the map is unchanged).
  PathCheckResult checkPath(const GridView& grid, const double* path, std::size_t n, double x, double y,
                            double skip, double distance);

  /// The cached distance field of the last map.
  const DistanceField& distanceField() const { return df_; }
  /// Bytes held by the planner's own buffers now (distance field, g, state, heap).
  std::size_t memoryBytes() const;
  /// Largest open-list size of the last search.
  std::size_t heapPeak() const { return heap_peak_; }
  /// Fixed bytes per cell of the buffers (distance 4 + g 8 + state 1).
  static constexpr int kBytesPerCell = 13;

 private:
  /// One search and smoothing with the hard constraint d >= params_.inscribed_radius.
  PlanResult planOnce(const GridView& grid, const Pose2D& start, const Pose2D& goal);
  struct Node {
    double f;
    float h;
    std::int32_t idx;
  };
  bool traversable(std::size_t idx) const;
  bool hardBlocked(std::size_t idx) const;
  double heuristic(int x, int y) const;
  void search(PlanResult& r, std::int32_t s_idx, std::int32_t g_idx, bool& found);
  bool pickToleranceGoal(const Pose2D& goal, bool require_closed, std::int32_t& out) const;

  AStarParams params_;
  PathSmoother smoother_;
  DistanceField df_;
  struct FreeDeleter {
    void operator()(void* p) const;
  };
  std::size_t cells_ = 0;                                 // size of g_ and state_
  std::unique_ptr<double[]> g_;                           // read only where state_ says seen
  std::unique_ptr<std::uint8_t[], FreeDeleter> state_;    // calloc'ed: zero pages are free
  std::vector<std::int32_t> touched_;                     // cells whose state_ is non-zero
  std::vector<Node> heap_;
  std::size_t heap_peak_ = 0;
  // Per-call context.
  GridView grid_;
  int gx_ = 0, gy_ = 0;
  /// keep_side: the start-goal line in cells (unit direction u, a point o on it, both in cell
  /// coordinates of cell centres) and which side is kept.
  struct SideLine {
    bool on = false;
    int side = 0;
    double ox = 0.0, oy = 0.0, ux = 1.0, uy = 0.0, res = 1.0, band = 0.8;
    /// [m] lateral offset of cell (x, y) on the side not kept or beyond the band on the kept
    /// side, capped at 1 m; 0 within the band on the kept side.
    double wrongOffset(int x, int y) const;
  };
  SideLine side_;
  std::uint8_t block_ = cost::kInscribed;
  CallMutex call_mutex_;
};

}  // namespace orchard_plugins
