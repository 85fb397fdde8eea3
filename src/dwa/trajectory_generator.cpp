#include "orchard_plugins/dwa/trajectory_generator.h"

#include <algorithm>
#include <cmath>

namespace orchard_plugins {

namespace {
constexpr double kPi = 3.141592653589793;

inline double wrapFast(double a) {
  if (a >= kPi) a -= 2.0 * kPi;
  if (a < -kPi) a += 2.0 * kPi;
  return a;
}

inline double clampd(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }
}  // namespace

void TrajectoryGenerator::samples(double v0, double v1, int nv, double w0, double w1, int nw,
                                  std::vector<double>& vs, std::vector<double>& ws) {
  vs.clear();
  ws.clear();
  for (int i = 0; i < nv; ++i) vs.push_back(nv == 1 ? v1 : v0 + (v1 - v0) * i / (nv - 1));
  for (int j = 0; j < nw; ++j) ws.push_back(nw == 1 ? clampd(0.0, w0, w1) : w0 + (w1 - w0) * j / (nw - 1));
  if (nw > 1 && w0 <= 0.0 && w1 >= 0.0) {
    // Make the straight line representable: snap the sample nearest to w = 0 onto it.
    std::size_t jz = 0;
    for (std::size_t j = 1; j < ws.size(); ++j)
      if (std::fabs(ws[j]) < std::fabs(ws[jz])) jz = j;
    ws[jz] = 0.0;
  }
}

void TrajectoryGenerator::rollout(const Pose2D& from, double v, double w, TrajPose* poses, double v_end,
                                  double accel) const {
  const double dt = dt_;
  const double cw = std::cos(w * dt), sw = std::sin(w * dt);
  double x = from.x, y = from.y, yaw = from.yaw;
  double c = std::cos(yaw), s = std::sin(yaw);
  double speed = v;
  const double dv = accel * dt, dyaw = w * dt;
  for (int k = 0; k < steps_; ++k) {
    // Eq. 2 with the heading's cosine and sine advanced by a rotation (no trigonometry per pose).
    const double step = speed * dt;
    speed = std::min(v_end, speed + dv);
    x += step * c;
    y += step * s;
    yaw = wrapFast(yaw + dyaw);
    const double c2 = c * cw - s * sw;
    s = s * cw + c * sw;
    c = c2;
    TrajPose& p = poses[k];
    p.x = x;
    p.y = y;
    p.yaw = yaw;
    p.c = c;
    p.s = s;
  }
}

}  // namespace orchard_plugins
