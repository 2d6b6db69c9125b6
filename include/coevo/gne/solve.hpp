// One-shot GNE(x) with a run-time choice of the method (for CLIs and scripts):
//   auto r = coevo::gne::solve(game, x, coevo::gne::Method::SolodovTseng);
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/forward_backward.hpp"

namespace coevo::gne {

enum class Method { Extragradient, SolodovTseng, ForwardBackward };

constexpr std::string_view to_string(Method m) noexcept {
  switch (m) {
    case Method::Extragradient: return "extragradient";
    case Method::SolodovTseng: return "solodov-tseng";
    case Method::ForwardBackward: return "pfb";
  }
  return "unknown";
}

/// "extragradient" | "eg", "solodov-tseng" | "st", "pfb" | "forward-backward"; nullopt otherwise.
inline std::optional<Method> method_from_string(std::string_view s) {
  if (s == "extragradient" || s == "eg") return Method::Extragradient;
  if (s == "solodov-tseng" || s == "st" || s == "solodov_tseng") return Method::SolodovTseng;
  if (s == "pfb" || s == "forward-backward" || s == "fb") return Method::ForwardBackward;
  return std::nullopt;
}

/// In the game's scalar (gne::scalar_t<G>): Result and Settings are BasicResult / BasicSettings of it.
template <Game G>
BasicResult<scalar_t<G>> solve(const G& game, const VecX<scalar_t<G>>& x, Method method,
                               const BasicSettings<scalar_t<G>>& settings = {}, const VecX<scalar_t<G>>& y0 = {}) {
  switch (method) {
    case Method::Extragradient: {
      Extragradient<G> s(settings);
      return y0.size() ? s.solve(game, x, y0) : s.solve(game, x);
    }
    case Method::SolodovTseng: {
      SolodovTseng<G> s(settings);
      return y0.size() ? s.solve(game, x, y0) : s.solve(game, x);
    }
    case Method::ForwardBackward: {
      ForwardBackward<G> s(settings);
      return y0.size() ? s.solve(game, x, y0) : s.solve(game, x);
    }
  }
  throw invalid_input("gne::solve: unknown method");
}

}  // namespace coevo::gne
