// Non-template parts of the co-evolution loop.
#include "coevo/coevolution/coevolution.hpp"

#include <cmath>
#include <sstream>

namespace coevo::coevolution {

std::optional<std::string> Settings::validate() const {
  std::ostringstream os;
  if (!(eps > 0) || !std::isfinite(eps)) os << "eps must be finite and > 0, got " << eps;
  else if (max_iter < 1) os << "max_iter must be >= 1, got " << max_iter;
  else if (!(time_limit_s > 0)) os << "time_limit_s must be > 0, got " << time_limit_s;
  else if (!(active_tol >= 0) || !std::isfinite(active_tol)) os << "active_tol must be finite and >= 0, got " << active_tol;
  else return std::nullopt;
  return os.str();
}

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
