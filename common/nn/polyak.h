// Polyak (exponential moving average) update of a target network, as FQL's target critic:
//   target = tau * online + (1 - tau) * target, element-wise over the flat parameter spans.
#pragma once

#include <algorithm>
#include <span>

#include "common/check.h"
#include "common/parallel.h"

namespace dfc::nn {

template <typename T>
void PolyakUpdate(std::span<const T> online, std::span<T> target, T tau) {
  DFC_CHECK(online.size() == target.size()) << "Polyak update between networks of " << online.size()
                                            << " and " << target.size() << " parameters";
  const T keep = T(1) - tau;
  const T* src = online.data();
  T* dst = target.data();
  const long n = static_cast<long>(online.size());
  ForEachElementChunk(n, [&](long begin, long end) {
#pragma omp simd
    for (long i = begin; i < end; ++i) dst[i] = tau * src[i] + keep * dst[i];
  });
}

}  // namespace dfc::nn
