// The defaults of the parts' own structs (KinematicLimits, FusionParams, Footprint, LaneChoiceParams,
// the critics, SmootherParams) are what the planner's conversions of its default parameters give
// them (DWAParams::limits(), fusion(), laneChoice(), ScoredSampler::configure(),
// AStarParams::smootherParams()), so a part used alone starts where the planner starts. A field a
// part has on its own (its off state, a value derived elsewhere) is named with the reason; a new
// field of a part belongs in one of the two lists.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <utility>

#include "orchard_plugins/critics/path_distance_critic.h"
#include "orchard_plugins/dwa/params.h"
#include "orchard_plugins/dwa/scored_sampler.h"
#include "orchard_plugins/improved_astar.h"
#include "orchard_plugins/improved_dwa.h"

using namespace orchard_plugins;

/// Each listed field of `part` (a default-constructed part) equals that of `conv` (the planner's
/// conversion of its defaults); a failure names the field by its place in the list.
template <typename T, typename... F>
void expectSameDefaults(const T& part, const T& conv, F T::*... fields) {
  int i = 0;
  auto check = [&](auto field) {
    ++i;
    EXPECT_EQ(part.*field, conv.*field) << "field " << i << " of the list differs";
  };
  (check(fields), ...);
}

TEST(ParamDefaults, KinematicLimitsAreTheDWAParams) {
  using K = KinematicLimits;
  expectSameDefaults(K(), DWAParams().limits(), &K::max_vel_x, &K::min_vel_x, &K::max_vel_theta, &K::acc_lim_x,
                     &K::acc_lim_theta);
}

TEST(ParamDefaults, FusionParamsAreTheDWAParams) {
  using F = FusionParams;
  // projection_back_window is not a DWAParams field; projection_forward_window is
  // max(3, 2 max_vel_x sim_time + 1).
  expectSameDefaults(F(), DWAParams().fusion(), &F::lookahead, &F::replan_lateral_error, &F::xy_goal_tolerance,
                     &F::yaw_goal_tolerance, &F::projection_back_window, &F::projection_forward_window);
}

TEST(ParamDefaults, FootprintIsTheDWAParams) {
  using F = Footprint;
  const ImprovedDWA dwa;
  expectSameDefaults(F(), dwa.footprint(), &F::length, &F::width, &F::padding, &F::circle_spacing, &F::radius,
                     &F::polygon);
}

TEST(ParamDefaults, LaneChoiceParamsAreTheDWAParams) {
  using L = LaneChoiceParams;
  const L part, conv = DWAParams().laneChoice();
  // ramp_length and pass_length are not DWAParams fields.
  expectSameDefaults(part, conv, &L::horizon, &L::margin, &L::max_offset, &L::half_width, &L::speed_min,
                     &L::min_travel, &L::nominal_speed, &L::ramp_length, &L::pass_length, &L::standing_distance,
                     &L::standing_static_gap);
  // Its own: standing_gap 0 (alone, standing tracks are ignored; the planner gives them
  // lane_standing_gap), static_clearance (the planner's is half_width + 0.05).
  EXPECT_NE(part.standing_gap, conv.standing_gap);
}

TEST(ParamDefaults, CriticsAreTheDWAParams) {
  using C = ClearanceCritic;
  const DWAParams p;
  ScoredSampler sampler;
  sampler.configure(p, 20);
  // terminal_horizon is threat_horizon, brake_decel emergency_decel, commit_time controller_period.
  expectSameDefaults(C(), sampler.clearance(), &C::clearance_cap, &C::conflict_angle, &C::forward_clearance,
                     &C::closing_gain, &C::lateral_clearance, &C::terminal_horizon, &C::brake_decel,
                     &C::commit_time, &C::moving_speed_min);
  // Its own: the switches and margins are off alone (use_conflict_cone, terminal_check,
  // moving_margin, moving_margin_rate, unwedge_depth), common_arc is derived
  // (target_vel_x sim_time), reject_only is set per sampling pass; VelocityCritic's target_vel
  // is 0 alone (as fast as allowed); the weights are each critic's.
  EXPECT_EQ(PathDistanceCritic().scale, p.path_distance_scale);
  const CriticContext ctx;  // ImprovedDWA fills it every cycle from these fields
  EXPECT_EQ(ctx.lookahead, p.lookahead);
  EXPECT_EQ(ctx.max_vel_x, p.max_vel_x);
  EXPECT_EQ(ctx.goal_tolerance, p.xy_goal_tolerance);
  EXPECT_EQ(ctx.horizon, p.sim_time);
}

TEST(ParamDefaults, SmootherParamsAreTheAStarParams) {
  using S = SmootherParams;
  const S part, conv = AStarParams().smootherParams();
  // shrink_steps and simplify are not AStarParams fields.
  expectSameDefaults(part, conv, &S::resample_step, &S::r_safe, &S::corner_fraction, &S::max_corner_cut,
                     &S::shrink_steps, &S::simplify);
  // Its own: inscribed_radius 0.25 alone (the robot's half width, the traditional planner's),
  // the planner's 0.33 adds the margin to every surface and a lidar cell's spread.
  EXPECT_NE(part.inscribed_radius, conv.inscribed_radius);
}

// A field of a part is checked once, by the part: the planner's validate() reports the part's
// message for it. Each case makes one field of P invalid.
template <typename P, typename Part>
void expectValidatedByPart(Part (P::*part)() const,
                           std::initializer_list<std::pair<const char*, void (*)(P&)>> cases) {
  for (const auto& c : cases) {
    P p;
    c.second(p);
    const std::string msg = (p.*part)().validate();
    EXPECT_FALSE(msg.empty()) << c.first;
    EXPECT_EQ(p.validate(), msg) << c.first;
  }
}

TEST(ParamDefaults, PartsFieldsAreValidatedByThePart) {
  expectValidatedByPart(&DWAParams::fusion,
                        {{"xy_goal_tolerance", [](DWAParams& p) { p.xy_goal_tolerance = 0.0; }},
                         {"yaw_goal_tolerance", [](DWAParams& p) { p.yaw_goal_tolerance = -0.1; }},
                         {"lookahead", [](DWAParams& p) { p.lookahead = 0.0; }},
                         {"replan_lateral_error", [](DWAParams& p) { p.replan_lateral_error = -0.3; }}});
  expectValidatedByPart(&AStarParams::smootherParams,
                        {{"r_safe", [](AStarParams& p) { p.r_safe = -1.0; }},
                         {"inscribed_radius", [](AStarParams& p) { p.inscribed_radius = -0.1; }},
                         {"resample_step", [](AStarParams& p) { p.resample_step = 1e-4; }},
                         {"corner_fraction", [](AStarParams& p) { p.corner_fraction = 0.6; }},
                         {"max_corner_cut", [](AStarParams& p) { p.max_corner_cut = -1.0; }}});
}
