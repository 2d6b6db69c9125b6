// The gain designs of issue 20 (docs/gains.md): per-agent light-touch gains, the matrix gain of
// eq:control_opt, the pre-stabilizing feedback H, and the independent verification of a gain.
#pragma once
#include "coevo/gain/certify.hpp"
#include "coevo/gain/matrix.hpp"
#include "coevo/gain/model.hpp"
#include "coevo/gain/per_agent.hpp"
#include "coevo/gain/prestabilize.hpp"
#include "coevo/gain/verify.hpp"
