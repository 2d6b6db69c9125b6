// Umbrella header: everything public in coevo.
#pragma once

#include "coevo/config.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/status.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/types.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/core/version.hpp"
#include "coevo/linalg/cholmod.hpp"
#include "coevo/linalg/dense_cholesky.hpp"
#include "coevo/linalg/spd_factorization.hpp"
#include "coevo/nlp/ipopt.hpp"

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/settings.hpp"
#include "coevo/sdp/solver.hpp"

#include "coevo/gne/file_game.hpp"
#include "coevo/gne/gne.hpp"
#include "coevo/gne/vgne_ipopt.hpp"

#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/dynamics/lti.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/network.hpp"
#include "coevo/dynamics/spectral.hpp"

#include "coevo/coevolution/certificates.hpp"
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/coevolution/market_game.hpp"

#include "coevo/lmi/expression.hpp"
#include "coevo/lmi/model.hpp"
#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/lmi_certificate.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/certificate/stability.hpp"

#include "coevo/problem/all.hpp"

#include "coevo/gain/gain.hpp"
