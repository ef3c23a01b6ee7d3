// Internal to matchers/: the learned matchers of deep/, built only with LibTorch.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "matchers/factory.h"

namespace matchloc {

using MatcherFactory = std::function<std::unique_ptr<Matcher>(const MatcherOptions&)>;

// By name, in the order users see them.
std::vector<std::pair<std::string, MatcherFactory>> learned_matcher_factories();

std::unique_ptr<FlowEstimator> make_learned_flow(const std::string& name,
                                                 const MatcherOptions& options);

}  // namespace matchloc
