#include "coevo/core/log.hpp"

#include <iostream>

namespace coevo {

std::ostream& log_stream(std::ostream* log) noexcept { return log ? *log : std::cout; }

}  // namespace coevo
