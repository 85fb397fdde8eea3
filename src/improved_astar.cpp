// Improved A* (paper eq. 5-6), see improved_astar.h.
#include "orchard_plugins/improved_astar.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace orchard_plugins {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kTieBreak = 1e-6;  // f = g + h * (1 + kTieBreak): equal costs resolve to the goal
// Neighbour order (fixed: part of the deterministic tie-breaking): E NE N NW W SW S SE.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
// State byte: bits 0-2 direction from the parent, then flags.
constexpr std::uint8_t kDirMask = 0x07;
constexpr std::uint8_t kSeen = 0x08;
constexpr std::uint8_t kClosed = 0x10;
constexpr std::uint8_t kHasParent = 0x20;
}  // namespace

const char* planStatusName(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kInvalidMap: return "invalid_map";
    case PlanStatus::kEmptyMap: return "empty_map";
    case PlanStatus::kInvalidResolution: return "invalid_resolution";
    case PlanStatus::kNonFiniteStart: return "non_finite_start";
    case PlanStatus::kNonFiniteGoal: return "non_finite_goal";
    case PlanStatus::kStartOffMap: return "start_off_map";
    case PlanStatus::kGoalOffMap: return "goal_off_map";
    case PlanStatus::kStartOccupied: return "start_occupied";
    case PlanStatus::kGoalOccupied: return "goal_occupied";
    case PlanStatus::kNoPath: return "no_path";
    case PlanStatus::kExpansionLimit: return "expansion_limit";
    case PlanStatus::kInvalidParams: return "invalid_params";
  }
  return "unknown";
}

std::string AStarParams::validate() const {
  std::ostringstream e;
  auto finite_ge = [&e](const char* name, double v, double lo) {
    if (!std::isfinite(v) || v < lo) e << name << " must be finite and >= " << lo << " (got " << v << "); ";
  };
  if (!std::isfinite(l1) || l1 <= 0.0) e << "l1 must be finite and > 0 (got " << l1 << "); ";
  finite_ge("l2", l2, 0.0);
  finite_ge("l3", l3, 0.0);
  finite_ge("alpha", alpha, 0.0);
  // The smoother's fields (resample_step, r_safe, inscribed_radius, corner_fraction,
  // max_corner_cut), checked where the smoother checks them.
  const std::string smoother = smootherParams().validate();
  if (!smoother.empty()) e << smoother << "; ";
  finite_ge("default_tolerance", default_tolerance, 0.0);
  finite_ge("keep_side_weight", keep_side_weight, 0.0);
  finite_ge("keep_side_band", keep_side_band, 0.0);
  if (keep_side < -1 || keep_side > 1) e << "keep_side must be -1 (right), 0 (either) or 1 (left); ";
  finite_ge("path_check_clearance", path_check_clearance, 0.0);
  finite_ge("min_trunk_clearance", min_trunk_clearance, 0.0);
  if (min_trunk_clearance > 1.0) e << "min_trunk_clearance must be <= 1; ";
  if (l1 > 1e6 || l2 > 1e6 || l3 > 1e6) e << "l1, l2 and l3 must be <= 1e6; ";
  if (lethal_cost < 1 || lethal_cost > 254) e << "lethal_cost must be in 1..254 (got " << lethal_cost << "); ";
  if (max_expansions < 0) e << "max_expansions must be >= 0 (got " << max_expansions << "); ";
  if (static_cast<int>(heuristic) > 2) e << "heuristic must be octile, euclidean or zero; ";
  if (std::isfinite(alpha) && std::isfinite(r_safe) && alpha * r_safe > 80.0)
    e << "alpha * r_safe must be <= 80 (exp overflow guard); ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

AStarParams AStarParams::preset(const std::string& name) {
  AStarParams p;
  if (name == "improved" || name.empty()) return p;
  if (name == "traditional") {
    p.l3 = 0.0;
    p.smooth = false;
    p.inscribed_radius = 0.25;    // the robot's half width: the clearance of move_base's planner
    p.path_check_clearance = 0.0;  // blocked only by a lethal cell on the path
    p.min_trunk_clearance = 0.0;   // the paper's baseline: the inscribed radius alone
    return p;
  }
  throw std::invalid_argument("unknown preset '" + name + "' (known: improved, traditional)");
}

PathCheckResult ImprovedAStar::checkPath(const GridView& grid, const double* path, std::size_t n, double x,
                                         double y, double skip, double distance) {
  if (!grid.valid()) return PathCheckResult();
  df_.update(grid, static_cast<std::uint8_t>(params_.lethal_cost));
  // Clearance 0: a point on a lethal cell (distance 0) is blocked, anything else is not.
  const double need = params_.path_check_clearance > 0.0 ? params_.path_check_clearance : 1e-6;
  return checkPathClearance(df_, path, n, x, y, skip, distance, need);
}

SmootherParams AStarParams::smootherParams() const {
  SmootherParams s;
  s.resample_step = resample_step;
  s.r_safe = r_safe;
  s.inscribed_radius = inscribed_radius;
  s.corner_fraction = corner_fraction;
  s.max_corner_cut = max_corner_cut;
  return s;
}

ImprovedAStar::ImprovedAStar(const AStarParams& params) : params_(params), smoother_(params.smootherParams()) {}

void ImprovedAStar::setParams(const AStarParams& params) {
  if (params.lethal_cost != params_.lethal_cost) df_.invalidate();
  params_ = params;
  smoother_.setParams(params.smootherParams());
}

void ImprovedAStar::FreeDeleter::operator()(void* p) const { std::free(p); }

std::size_t ImprovedAStar::memoryBytes() const {
  return df_.memoryBytes() + cells_ * (sizeof(double) + sizeof(std::uint8_t)) +
         heap_.capacity() * sizeof(Node) + touched_.capacity() * sizeof(std::int32_t);
}

inline bool ImprovedAStar::traversable(std::size_t idx) const {
  const std::uint8_t c = grid_.data[idx];
  if (c == cost::kUnknown) {
    if (!params_.allow_unknown) return false;
  } else if (c >= block_) {
    return false;
  }
  return df_.data()[idx] >= static_cast<float>(params_.inscribed_radius);
}

inline bool ImprovedAStar::hardBlocked(std::size_t idx) const {
  const std::uint8_t c = grid_.data[idx];
  if (c == cost::kUnknown) return !params_.allow_unknown;
  return c >= params_.lethal_cost || df_.data()[idx] <= 0.0f;
}

inline double ImprovedAStar::heuristic(int x, int y) const {
  const int dx = std::abs(x - gx_);
  const int dy = std::abs(y - gy_);
  switch (params_.heuristic) {
    case Heuristic::kOctile: {
      const int mn = std::min(dx, dy), mx = std::max(dx, dy);
      return (mx + (kSqrt2 - 1.0) * mn) * grid_.resolution;
    }
    case Heuristic::kEuclidean:
      return std::sqrt(static_cast<double>(dx) * dx + static_cast<double>(dy) * dy) * grid_.resolution;
    case Heuristic::kZero:
      break;
  }
  return 0.0;
}

double ImprovedAStar::SideLine::wrongOffset(int x, int y) const {
  const double e = (ux * (y - oy) - uy * (x - ox)) * res;  // > 0: left of the way from start to goal
  const double kept = side * e;
  const double wrong = kept < 0.0 ? -kept : (kept > band ? kept : 0.0);
  return std::min(wrong, 1.0);
}

bool ImprovedAStar::pickToleranceGoal(const Pose2D& goal, bool require_closed, std::int32_t& out) const {
  const double tol = params_.default_tolerance;
  if (!(tol > 0.0)) return false;
  const double res = grid_.resolution;
  // Search radius in cells, bounded by the grid's extent (width + height exceeds its diagonal):
  // a larger tolerance reaches no further, and the int conversion of ceil(tol / res) would
  // overflow (1.08e8 m at 5 cm) and leave an empty search square.
  const double r_cells = std::ceil(tol / res) + 1.0;
  const int r_max = grid_.width + grid_.height;
  const int r = r_cells < r_max ? static_cast<int>(r_cells) : r_max;
  Cell gc;
  grid_.worldToCell(goal.x, goal.y, gc);
  double best = std::numeric_limits<double>::infinity();
  std::int32_t best_idx = -1;
  for (int y = std::max(0, gc.y - r); y <= std::min(grid_.height - 1, gc.y + r); ++y) {
    for (int x = std::max(0, gc.x - r); x <= std::min(grid_.width - 1, gc.x + r); ++x) {
      double wx, wy;
      grid_.cellToWorld(x, y, wx, wy);
      const double d = std::hypot(wx - goal.x, wy - goal.y);
      if (d > tol) continue;
      // keep_side: a cell on the other side counts its offset twice (nearest on the kept side).
      const double score = side_.on ? d + side_.wrongOffset(x, y) : d;
      if (score >= best) continue;  // strict: the lowest index wins a tie (row-major scan)
      const std::size_t idx = grid_.index(x, y);
      if (!traversable(idx)) continue;
      if (require_closed && !(state_[idx] & kClosed)) continue;
      best = score;
      best_idx = static_cast<std::int32_t>(idx);
    }
  }
  if (best_idx < 0) return false;
  out = best_idx;
  return true;
}

void ImprovedAStar::search(PlanResult& r, std::int32_t s_idx, std::int32_t g_idx, bool& found) {
  const int w = grid_.width;
  const int h = grid_.height;
  const double res = grid_.resolution;
  const double l1 = params_.l1;
  const double l2 = params_.l2 * (1.0 + kTieBreak);
  const double l3 = params_.l3;
  const double alpha = params_.alpha;
  const float r_safe = static_cast<float>(params_.r_safe);
  const bool penalty = l3 > 0.0 && params_.r_safe > 0.0;
  const bool keep = side_.on;
  const double keep_w = params_.keep_side_weight;
  const float* d = df_.data().data();
  double* g = g_.get();
  std::uint8_t* st = state_.get();
  std::vector<std::int32_t>& touched = touched_;
  const std::int64_t cap = params_.max_expansions;
  const std::ptrdiff_t off[8] = {1, 1 + w, w, w - 1, -1, -1 - w, -w, 1 - w};
  const double step[8] = {res, res * kSqrt2, res, res * kSqrt2, res, res * kSqrt2, res, res * kSqrt2};

  auto worse = [](const Node& a, const Node& b) {
    if (a.f != b.f) return a.f > b.f;
    if (a.h != b.h) return a.h > b.h;
    return a.idx > b.idx;
  };
  heap_.clear();
  gx_ = g_idx % w;
  gy_ = g_idx / w;
  g[s_idx] = 0.0;
  st[s_idx] = kSeen;
  touched.push_back(s_idx);
  {
    const double hs = heuristic(s_idx % w, s_idx / w);
    heap_.push_back(Node{l2 * hs, static_cast<float>(hs), s_idx});
  }
  heap_peak_ = 1;
  std::int64_t expansions = 0;
  found = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), worse);
    const Node cur = heap_.back();
    heap_.pop_back();
    const std::int32_t ci = cur.idx;
    if (st[ci] & kClosed) continue;  // stale duplicate
    st[ci] |= kClosed;
    ++expansions;
    if (ci == g_idx) {
      found = true;
      break;
    }
    if (cap > 0 && expansions >= cap) break;
    const int cx = ci % w;
    const int cy = ci / w;
    const double gc = g[ci];
    // A cell that is not traversable can only be the start or on its escape chain: from there
    // moves go to traversable cells or, through cells that are not hard-blocked, outward
    // (clearance not decreasing); the corner rule then only needs non-hard-blocked cells.
    const bool escaping = !traversable(static_cast<std::size_t>(ci));
    // Blocked state of the 4 orthogonal neighbours (for the no-corner-cutting rule).
    bool open4[4];
    for (int k = 0; k < 4; ++k) {
      const int nx = cx + kDx[2 * k], ny = cy + kDy[2 * k];
      const auto ni = static_cast<std::size_t>(ci + off[2 * k]);
      open4[k] = nx >= 0 && ny >= 0 && nx < w && ny < h &&
                 (escaping ? !hardBlocked(ni) : traversable(ni));
    }
    for (int k = 0; k < 8; ++k) {
      if (k & 1) {
        // Diagonal k lies between orthogonals k-1 and k+1 (mod 8): both must be open.
        if (!open4[k >> 1] || !open4[((k + 1) & 7) >> 1]) continue;
        const int nx = cx + kDx[k], ny = cy + kDy[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        if (!escaping && !traversable(static_cast<std::size_t>(ci + off[k]))) continue;
      } else if (!open4[k >> 1]) {
        continue;
      }
      const std::int32_t ni = static_cast<std::int32_t>(ci + off[k]);
      if (escaping && !traversable(static_cast<std::size_t>(ni)) &&
          (hardBlocked(static_cast<std::size_t>(ni)) || d[ni] < d[ci]))
        continue;
      const std::uint8_t ns = st[ni];
      if (ns & kClosed) continue;
      double c = l1;
      if (penalty) {
        const float dn = d[ni];
        if (dn < r_safe) c += l3 * clearancePenalty(alpha, r_safe, dn);  // eq. 6
      }
      if (keep) c += keep_w * side_.wrongOffset(cx + kDx[k], cy + kDy[k]);
      const double ng = gc + step[k] * c;
      if (ns & kSeen) {
        if (ng >= g[ni]) continue;
      } else {
        touched.push_back(ni);
      }
      g[ni] = ng;
      st[ni] = static_cast<std::uint8_t>(kSeen | kHasParent | k);
      const double hn = heuristic(cx + kDx[k], cy + kDy[k]);
      heap_.push_back(Node{ng + l2 * hn, static_cast<float>(hn), ni});
      std::push_heap(heap_.begin(), heap_.end(), worse);
    }
    if (heap_.size() > heap_peak_) heap_peak_ = heap_.size();
  }
  r.expansions = expansions;
}

PlanResult ImprovedAStar::plan(const GridView& grid, const Pose2D& start, const Pose2D& goal) {
  if (!(params_.min_trunk_clearance > 0.0) || !params_.validate().empty()) return planOnce(grid, start, goal);
  // The trunk floor where room exists: a search with the inscribed radius raised by it first.
  const AStarParams keep = params_;
  AStarParams floor = keep;
  floor.inscribed_radius = keep.inscribed_radius + keep.min_trunk_clearance;
  params_ = floor;
  smoother_.setParams(floor.smootherParams());
  PlanResult r = planOnce(grid, start, goal);
  params_ = keep;
  smoother_.setParams(keep.smootherParams());
  if (r.ok()) return r;
  PlanResult r2 = planOnce(grid, start, goal);
  r2.compute_ms += r.compute_ms;
  if (r2.ok()) {
    std::ostringstream m;
    m << r2.message << "; no path keeps min_trunk_clearance (" << keep.min_trunk_clearance
      << " m beyond inscribed_radius): planned on inscribed_radius alone";
    r2.message = m.str();
  }
  return r2;
}

PlanResult ImprovedAStar::planOnce(const GridView& grid, const Pose2D& start, const Pose2D& goal) {
  const auto t0 = Clock::now();
  PlanResult r;
  auto fail = [&](PlanStatus s, const std::string& msg) {
    r.status = s;
    r.message = msg;
    r.compute_ms = msSince(t0);
    return r;
  };
  const std::string perr = params_.validate();
  if (!perr.empty()) return fail(PlanStatus::kInvalidParams, "invalid parameters: " + perr);
  if (grid.width <= 0 || grid.height <= 0) return fail(PlanStatus::kEmptyMap, "the map has no cells");
  if (!std::isfinite(grid.resolution) || grid.resolution <= 0.0) {
    std::ostringstream s;
    s << "resolution must be finite and > 0 (got " << grid.resolution << ")";
    return fail(PlanStatus::kInvalidResolution, s.str());
  }
  if (grid.data == nullptr) return fail(PlanStatus::kInvalidMap, "the map has no data");
  if (!std::isfinite(grid.origin_x) || !std::isfinite(grid.origin_y))
    return fail(PlanStatus::kInvalidMap, "the map origin is not finite");
  if (grid.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    return fail(PlanStatus::kInvalidMap, "the map has more than 2^31 cells");
  if (!start.finite()) return fail(PlanStatus::kNonFiniteStart, "start pose has a NaN or infinite value");
  if (!goal.finite()) return fail(PlanStatus::kNonFiniteGoal, "goal pose has a NaN or infinite value");
  Cell sc, gc;
  if (!grid.worldToCell(start.x, start.y, sc)) {
    std::ostringstream s;
    s << "start (" << start.x << ", " << start.y << ") is outside the map";
    return fail(PlanStatus::kStartOffMap, s.str());
  }
  if (!grid.worldToCell(goal.x, goal.y, gc)) {
    std::ostringstream s;
    s << "goal (" << goal.x << ", " << goal.y << ") is outside the map";
    return fail(PlanStatus::kGoalOffMap, s.str());
  }

  // Distance field (cached while the map is unchanged).
  const auto td = Clock::now();
  r.distance_field_cached = !df_.update(grid, static_cast<std::uint8_t>(params_.lethal_cost));
  r.distance_field_ms = msSince(td);

  const auto ts = Clock::now();
  grid_ = grid;
  side_ = SideLine();
  {
    const double lx = goal.x - start.x, ly = goal.y - start.y, len = std::hypot(lx, ly);
    if (params_.keep_side != 0 && params_.keep_side_weight > 0.0 && len > grid.resolution) {
      side_.on = true;
      side_.side = params_.keep_side;
      side_.res = grid.resolution;
      side_.band = params_.keep_side_band;
      side_.ux = lx / len;
      side_.uy = ly / len;
      // The line through the start in cell units (a cell's centre is at index + 0.5).
      side_.ox = (start.x - grid.origin_x) / grid.resolution - 0.5;
      side_.oy = (start.y - grid.origin_y) / grid.resolution - 0.5;
    }
  }
  // costmap_2d's INSCRIBED (253): the robot's inscribed circle touches an obstacle there. Not on a
  // path (search and smoothing) unless allow_inscribed; then only lethal_cost and the distance.
  block_ = static_cast<std::uint8_t>(params_.allow_inscribed ? params_.lethal_cost
                                                             : std::min<int>(params_.lethal_cost, cost::kInscribed));
  const std::size_t n = grid.size();
  if (cells_ != n) {
    // g is never read before it is written (the state byte says so); the state comes zeroed.
    state_.reset();
    g_.reset(new double[n]);
    state_.reset(static_cast<std::uint8_t*>(std::calloc(n, 1)));
    if (!state_) {
      g_.reset();
      cells_ = 0;
      return fail(PlanStatus::kInvalidMap, "out of memory for the search buffers");
    }
    cells_ = n;
    touched_.clear();
  } else {
    // Reset only the cells the previous search touched.
    for (const std::int32_t i : touched_) state_[static_cast<std::size_t>(i)] = 0;
    touched_.clear();
  }
  const auto s_idx = static_cast<std::int32_t>(grid.index(sc.x, sc.y));
  auto g_idx = static_cast<std::int32_t>(grid.index(gc.x, gc.y));
  const bool escape = !traversable(static_cast<std::size_t>(s_idx));
  if (escape && (!params_.escape_start || hardBlocked(static_cast<std::size_t>(s_idx)))) {
    std::ostringstream s;
    s << "start cell (" << sc.x << ", " << sc.y << ") is not traversable (cost "
      << int(grid.at(sc.x, sc.y)) << ", clearance " << df_.distance(sc.x, sc.y) << " m)";
    return fail(PlanStatus::kStartOccupied, s.str());
  }
  if (!traversable(static_cast<std::size_t>(g_idx))) {
    std::int32_t alt;
    if (!pickToleranceGoal(goal, false, alt)) {
      std::ostringstream s;
      s << "goal cell (" << gc.x << ", " << gc.y << ") is not traversable (cost "
        << int(grid.at(gc.x, gc.y)) << ", clearance " << df_.distance(gc.x, gc.y)
        << " m) and no free cell lies within default_tolerance " << params_.default_tolerance << " m";
      return fail(PlanStatus::kGoalOccupied, s.str());
    }
    g_idx = alt;
    r.goal_adjusted = true;
  }
  bool found = false;
  search(r, s_idx, g_idx, found);
  if (!found) {
    const bool limited = params_.max_expansions > 0 && r.expansions >= params_.max_expansions;
    if (limited) {
      r.search_ms = msSince(ts);
      std::ostringstream s;
      s << "search stopped at max_expansions " << params_.max_expansions;
      return fail(PlanStatus::kExpansionLimit, s.str());
    }
    std::int32_t alt;
    if (!pickToleranceGoal(goal, true, alt)) {
      r.search_ms = msSince(ts);
      std::ostringstream s;
      s << "no path from (" << start.x << ", " << start.y << ") to (" << goal.x << ", " << goal.y
        << ") after " << r.expansions << " expansions";
      return fail(PlanStatus::kNoPath, s.str());
    }
    g_idx = alt;
    r.goal_adjusted = true;
  }
  // Path extraction (goal -> start through the parent directions).
  std::vector<std::int32_t> cells;
  for (std::int32_t c = g_idx;;) {
    cells.push_back(c);
    const std::uint8_t s = state_[c];
    if (!(s & kHasParent) || c == s_idx) break;
    const int k = s & kDirMask;
    c = static_cast<std::int32_t>(c - (kDx[k] + static_cast<std::ptrdiff_t>(kDy[k]) * grid.width));
  }
  std::reverse(cells.begin(), cells.end());
  r.raw_cells = cells.size();
  std::vector<PathSmoother::Vec2> pts;
  pts.reserve(cells.size() + 1);
  pts.emplace_back(start.x, start.y);
  for (std::size_t i = 1; i + 1 < cells.size(); ++i) {
    double wx, wy;
    grid.cellToWorld(cells[i] % grid.width, cells[i] / grid.width, wx, wy);
    pts.emplace_back(wx, wy);
  }
  if (r.goal_adjusted) {
    double wx, wy;
    grid.cellToWorld(g_idx % grid.width, g_idx / grid.width, wx, wy);
    pts.emplace_back(wx, wy);
  } else {
    pts.emplace_back(goal.x, goal.y);
  }
  r.search_ms = msSince(ts);

  const auto tm = Clock::now();
  if (params_.smooth) {
    CostLimit limit;
    limit.grid = &grid_;
    limit.block = block_;
    r.poses = smoother_.smooth(pts, goal.yaw, df_, &r.smoothing, limit);
  } else {
    r.poses = PathSmoother::resample(pts, 0.0, goal.yaw);
  }
  r.smooth_ms = msSince(tm);
  double len = 0.0;
  double minc = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < r.poses.size(); ++i) {
    if (i > 0) len += std::hypot(r.poses[i].x - r.poses[i - 1].x, r.poses[i].y - r.poses[i - 1].y);
    minc = std::min(minc, static_cast<double>(df_.distanceAt(r.poses[i].x, r.poses[i].y)));
  }
  r.length = len;
  r.min_clearance = minc;
  r.status = PlanStatus::kOk;
  if (r.goal_adjusted) {
    double wx, wy;
    grid.cellToWorld(g_idx % grid.width, g_idx / grid.width, wx, wy);
    std::ostringstream s;
    s << "goal moved within default_tolerance to (" << wx << ", " << wy << ")";
    r.message = s.str();
  } else {
    r.message = "ok";
  }
  if (escape) {
    r.start_escaped = true;
    r.message += "; start within the inscribed radius / inflation: left along increasing clearance";
  }
  r.compute_ms = msSince(t0);
  return r;
}

}  // namespace orchard_plugins
