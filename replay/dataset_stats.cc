#include "replay/dataset_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace dfc::replay {
namespace {

Moments Summarize(const std::vector<double>& v) {
  Moments m;
  if (v.empty()) return m;
  double sum = 0;
  m.min = v[0];
  m.max = v[0];
  for (double x : v) {
    sum += x;
    m.min = std::min(m.min, x);
    m.max = std::max(m.max, x);
  }
  m.mean = sum / static_cast<double>(v.size());
  double sq = 0;
  for (double x : v) sq += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(sq / static_cast<double>(v.size()));
  return m;
}

}  // namespace

DatasetStats ComputeStats(const Dataset& d) {
  DatasetStats s;
  s.transitions = d.size();
  s.episodes = d.episodes();
  std::vector<double> rewards(d.rewards.begin(), d.rewards.end()), returns, lengths;
  double ret = 0, len = 0, masks = 0;
  bool success = false;
  std::int64_t successes = 0;
  for (std::int64_t i = 0; i < d.size(); ++i) {
    ret += d.rewards[i];
    len += 1;
    masks += d.masks[i];
    success = success || d.masks[i] == 0.0f;
    const bool last = d.terminals[i] != 0.0f || i + 1 == d.size();
    if (last) {
      returns.push_back(ret);
      lengths.push_back(len);
      successes += success;
      ret = 0;
      len = 0;
      success = false;
    }
  }
  s.reward = Summarize(rewards);
  s.episode_return = Summarize(returns);
  s.episode_length = Summarize(lengths);
  s.mask_mean = d.size() > 0 ? masks / static_cast<double>(d.size()) : 0;
  s.success_fraction =
      returns.empty() ? 0 : static_cast<double>(successes) / static_cast<double>(returns.size());
  for (float a : d.actions) s.action_abs_max = std::max(s.action_abs_max, double(std::abs(a)));
  return s;
}

}  // namespace dfc::replay
