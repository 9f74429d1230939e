// The play oracle's plan (OGBench's PlanOracle, docs/tasks.md "Data: play and noisy"): keyframe
// poses of the pinch site (a position and a yaw: every keyframe's rotation is Rz(yaw) only) with
// a grasp value in [0, 1], sampled every control step (0.05 s): position and grasp linearly, the
// yaw along the rotation geodesic. Temporally correlated noise N(0, 1) * (.05, .05, .05, .3, 1) *
// noise, smoothed over time by a Gaussian of sigma `noise_smoothing` steps (reflecting at the
// ends), is added to the absolute plan. The keyframes of each subtask are in manip_keyframes.h.
//
// The pure helpers (yaw wrapping, the symmetric yaw, the screw midpoint, the Gaussian taps and
// the reflecting filter) are exposed for tests.
//
// Thread-safety: ManipPlan is a plain value (one owner); the free functions are pure.
#pragma once

#include <array>
#include <vector>

#include "actor/envs/manip_info.h"
#include "common/rng.h"

namespace dfc::actor {

// The env's control step and the action's scale per dimension [dx, dy, dz, dyaw, dgrip].
constexpr double kManipControlDt = 0.05;
constexpr std::array<double, 5> kManipActionScale = {0.05, 0.05, 0.05, 0.3, 1.0};

// One keyframe of a plan: when (s after the plan starts), where the pinch site should be, its yaw
// (any real: only Rz(yaw) matters) and the gripper target (0 open, 1 closed).
struct Keyframe {
  double t = 0;
  Vec3 pos{};
  double yaw = 0;
  double grasp = 0;
};

// `a` wrapped into (-pi, pi].
double WrapPi(double a);
// `a` wrapped into [0, 2 pi) (OGBench's get_yaw of a pose).
double Yaw2Pi(double a);
// The yaw among obj_yaw + k 2 pi / n, k in [-n, n], nearest to eff_yaw (the first on a tie): a
// cube looks the same every quarter turn (n = 4), a handle every half turn (n = 2).
double SymmetricYaw(double eff_yaw, double obj_yaw, int n);
// The SE(3) geodesic midpoint of two Rz-only poses (a screw motion, so the position is not the
// plain midpoint when the yaws differ); fills pos and yaw of the result.
Keyframe ScrewMidpoint(const Keyframe& a, const Keyframe& b);

// The normalised Gaussian taps of sigma `sigma`: 2 r + 1 of them, r = int(4 sigma + 0.5) (the
// radius at which the Gaussian is truncated at 4 sigma, as scipy's gaussian_filter1d).
std::vector<double> GaussianTaps(double sigma);
// out[i * stride] = sum_k taps[k] in[(i + k - r) * stride], indices reflected at the ends
// (d c b a | a b c d | d c b a: the edge sample repeats). `in` and `out` must not alias.
void SmoothReflect(const double* in, int n, int stride, const std::vector<double>& taps,
                   double* out);

// A plan: one row [x, y, z, yaw, grasp] per control step from t = 0 while t < the last
// keyframe's time. Build reuses its buffers, so after the first plans it allocates nothing.
class ManipPlan {
 public:
  using Row = std::array<double, 5>;

  // Samples the keyframes (count >= 2, times increasing) every kManipControlDt and adds the
  // smoothed noise (none when noise == 0); draws 5 normals per row from `rng`.
  void Build(const Keyframe* keyframes, int count, double noise, double noise_smoothing, Rng& rng);

  int size() const { return static_cast<int>(rows_.size()); }
  const Row& row(int i) const { return rows_[static_cast<std::size_t>(i)]; }

 private:
  std::vector<Row> rows_;
  std::vector<double> noise_, smoothed_, taps_;
  double taps_sigma_ = -1;
};

// The plain (noise-free) sample of the keyframes at time t (keyframes[0].t <= t <
// keyframes[count - 1].t): position and grasp linear, yaw along the geodesic, wrapped to
// (-pi, pi].
ManipPlan::Row SamplePlan(const Keyframe* keyframes, int count, double t);

}  // namespace dfc::actor
