// The general co-evolution problem module (namespace coevo::problem): the model, the market as a
// producer, the exact constants, the light-touch adapter, the coevo-problem/1 file format, the game of
// expression-defined f_i and the checks of their supplied bounds.
#pragma once
#include "coevo/problem/bounds.hpp"
#include "coevo/problem/constants.hpp"
#include "coevo/problem/expression_game.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/light_touch.hpp"
#include "coevo/problem/market.hpp"
#include "coevo/problem/problem.hpp"
