// ReturnCdfFigure: return distributions at one (s, a) as empirical CDFs (common/plot/cdf.h), for
// `dfc report` (the critics alone) and `dfc inspect --plot` (the critics against a truth from
// --rollouts or --truth). Each distribution is a step function, every sample a step of 1/n, so the
// main critic's sorted quantiles, the flow critic's sorted ODE samples and a thousand Monte Carlo
// returns read on one axis; a 16-sample histogram would mostly show its binning.
//
// Thread-safety: a pure function of its arguments.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/plot/figure.h"

namespace dfc::deploy {

struct ReturnCdfInputs {
  std::string title;
  std::string x_label = "return";
  std::vector<double> main;   // main critic's quantiles (empty: none, e.g. FQL)
  std::vector<double> flow;   // flow critic's ODE samples (empty: none)
  std::vector<double> truth;  // Monte Carlo returns or a file's samples (empty: no truth)
  std::string truth_label;    // legend text of the truth, e.g. "truth (1000 rollouts)"
  std::vector<double> huber;  // the truth's Huber quantiles at the critic's levels (may be empty)
  std::string huber_label;
  std::optional<double> mean;  // the main critic's mean: a dashed marker
};

// x: every sample's range, padded by 5 %; y: the CDF, 0 to 1. Series, back to front: the truth
// (black, the widest), its Huber quantiles (grey), the flow critic (orange), the main critic
// (blue); the legend names each that has samples.
plot::Figure ReturnCdfFigure(const ReturnCdfInputs& in);

}  // namespace dfc::deploy
