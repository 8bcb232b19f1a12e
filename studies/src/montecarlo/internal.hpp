#pragma once
// Functions shared by the Monte Carlo source files (not part of the public API).
#include <string>
#include <vector>

#include "auvdx/studies/montecarlo.hpp"

namespace auvdx::studies::montecarlo_detail {

/// The uncertain parameters' values of every sample of case c (sample order).
std::vector<std::vector<double>> parameter_values(const MonteCarloInputs& in,
                                                  const MonteCarloResult& r, std::size_t c);

/// "diverges or has RMS_e_L > 0.5 …": what makes a run fail (after "a run fails when it").
std::string failure_definition(const MonteCarloSettings& s);

/// The parameters with the largest |Spearman ρ| for index `pos` of a case (at most k; ρ = 0
/// and undefined left out), largest first.
std::vector<std::size_t> most_influential(const CaseSummary& c, std::size_t pos, std::size_t k);

}  // namespace auvdx::studies::montecarlo_detail
