#include "actor/experts/manip_plan.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"

namespace dfc::actor {

double WrapPi(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a <= 0) a += 2 * M_PI;
  return a - M_PI;
}

double Yaw2Pi(double a) {
  const double w = WrapPi(a);
  return w < 0 ? w + 2 * M_PI : w;
}

double SymmetricYaw(double eff_yaw, double obj_yaw, int n) {
  double best = obj_yaw - 2 * M_PI;
  for (int k = -n; k <= n; ++k) {
    const double y = k * 2 * M_PI / n + obj_yaw;
    if (std::abs(eff_yaw - y) < std::abs(eff_yaw - best)) best = y;
  }
  return best;
}

namespace {

// V(theta) of SE(3)'s exponential for a rotation theta about z, applied to the xy part (z passes
// through unchanged): V = (sin t / t) I + ((1 - cos t) / t) J with J the quarter turn.
void ApplyV(double theta, const double in[2], double out[2]) {
  double s, c;  // sin(t) / t and (1 - cos(t)) / t
  if (std::abs(theta) < 1e-6) {
    s = 1 - theta * theta / 6;
    c = theta / 2;
  } else {
    s = std::sin(theta) / theta;
    c = (1 - std::cos(theta)) / theta;
  }
  out[0] = s * in[0] - c * in[1];
  out[1] = c * in[0] + s * in[1];
}

void ApplyVInverse(double theta, const double in[2], double out[2]) {
  double s, c;
  if (std::abs(theta) < 1e-6) {
    s = 1 - theta * theta / 6;
    c = theta / 2;
  } else {
    s = std::sin(theta) / theta;
    c = (1 - std::cos(theta)) / theta;
  }
  const double det = s * s + c * c;  // V is a scaled rotation: its inverse is its transpose / det
  out[0] = (s * in[0] + c * in[1]) / det;
  out[1] = (-c * in[0] + s * in[1]) / det;
}

}  // namespace

Keyframe ScrewMidpoint(const Keyframe& a, const Keyframe& b) {
  // a * exp(log(a^-1 b) / 2): the relative motion's twist, halved.
  const double theta = WrapPi(b.yaw - a.yaw);
  const double ca = std::cos(a.yaw), sa = std::sin(a.yaw);
  const double d[2] = {b.pos[0] - a.pos[0], b.pos[1] - a.pos[1]};
  const double rel[2] = {ca * d[0] + sa * d[1], -sa * d[0] + ca * d[1]};  // in a's frame
  double v[2];
  ApplyVInverse(theta, rel, v);
  const double half_v[2] = {v[0] / 2, v[1] / 2};
  double t[2];
  ApplyV(theta / 2, half_v, t);
  Keyframe m;
  m.pos = {a.pos[0] + ca * t[0] - sa * t[1], a.pos[1] + sa * t[0] + ca * t[1],
           (a.pos[2] + b.pos[2]) / 2};
  m.yaw = a.yaw + theta / 2;
  return m;
}

std::vector<double> GaussianTaps(double sigma) {
  DFC_CHECK(sigma > 0);
  const int r = static_cast<int>(4.0 * sigma + 0.5);
  std::vector<double> taps(static_cast<std::size_t>(2 * r + 1));
  double sum = 0;
  for (int k = -r; k <= r; ++k) {
    taps[static_cast<std::size_t>(k + r)] = std::exp(-0.5 * k * k / (sigma * sigma));
    sum += taps[static_cast<std::size_t>(k + r)];
  }
  for (double& w : taps) w /= sum;
  return taps;
}

namespace {

// Index i reflected into [0, n) with the edge sample repeated (scipy's "reflect").
int Reflect(int i, int n) {
  while (i < 0 || i >= n) {
    if (i < 0) i = -i - 1;
    if (i >= n) i = 2 * n - i - 1;
  }
  return i;
}

}  // namespace

void SmoothReflect(const double* in, int n, int stride, const std::vector<double>& taps,
                   double* out) {
  const int r = static_cast<int>(taps.size() / 2);
  for (int i = 0; i < n; ++i) {
    double acc = 0;
    for (int k = -r; k <= r; ++k) {
      acc += taps[static_cast<std::size_t>(k + r)] * in[Reflect(i + k, n) * stride];
    }
    out[i * stride] = acc;
  }
}

ManipPlan::Row SamplePlan(const Keyframe* kf, int count, double t) {
  // The segment [s, s + 1] with kf[s].t <= t (numpy's searchsorted(..., side='right') - 1).
  int s = 0;
  while (s + 2 < count && kf[s + 1].t <= t) ++s;
  const Keyframe& a = kf[s];
  const Keyframe& b = kf[s + 1];
  const double alpha = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
  ManipPlan::Row row;
  for (int i = 0; i < 3; ++i) row[i] = a.pos[i] + alpha * (b.pos[i] - a.pos[i]);
  row[3] = WrapPi(a.yaw + alpha * WrapPi(b.yaw - a.yaw));
  row[4] = a.grasp + alpha * (b.grasp - a.grasp);
  return row;
}

void ManipPlan::Build(const Keyframe* kf, int count, double noise, double noise_smoothing,
                      Rng& rng) {
  DFC_CHECK(count >= 2);
  rows_.clear();
  const double t_max = kf[count - 1].t;
  // Accumulated like OGBench's `t += dt`, so the row count is the same.
  for (double t = 0.0; t < t_max; t += kManipControlDt) rows_.push_back(SamplePlan(kf, count, t));
  if (noise <= 0 || rows_.empty()) return;
  const int n = size();
  noise_.resize(static_cast<std::size_t>(n) * 5);
  smoothed_.resize(noise_.size());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 5; ++j) noise_[i * 5 + j] = rng.Normal() * kManipActionScale[j] * noise;
  }
  if (noise_smoothing > 0) {
    if (taps_sigma_ != noise_smoothing) {
      taps_ = GaussianTaps(noise_smoothing);
      taps_sigma_ = noise_smoothing;
    }
    for (int j = 0; j < 5; ++j) SmoothReflect(&noise_[j], n, 5, taps_, &smoothed_[j]);
  } else {
    smoothed_ = noise_;
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 5; ++j) rows_[i][j] += smoothed_[i * 5 + j];
  }
}

}  // namespace dfc::actor
