// Non-template parts of the co-evolution loop.
#include "coevo/coevolution/coevolution.hpp"

#include <cmath>
#include <sstream>

namespace coevo::coevolution {

double observed_rate(const std::vector<double>& errors, double floor, double* max_ratio) {
  // Least squares of log e_k = a + k log(rate) over the leading steps with e_k >= floor.
  double sk = 0, sl = 0, skk = 0, skl = 0, ratio = 0;
  int count = 0;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    const double e = errors[k];
    if (!(e >= floor) || !(e > 0)) break;
    const double kk = static_cast<double>(k), l = std::log(e);
    sk += kk;
    sl += l;
    skk += kk * kk;
    skl += kk * l;
    if (k > 0) ratio = std::max(ratio, e / errors[k - 1]);
    ++count;
  }
  if (max_ratio) *max_ratio = count >= 2 ? ratio : std::numeric_limits<double>::quiet_NaN();
  if (count < 2) return std::numeric_limits<double>::quiet_NaN();
  const double c = static_cast<double>(count);
  const double slope = (c * skl - sk * sl) / (c * skk - sk * sk);
  return std::exp(slope);
}

}  // namespace coevo::coevolution
