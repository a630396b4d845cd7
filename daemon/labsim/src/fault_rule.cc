// Fault rules (fault_rule.h).
#include "rmc/labsim/fault_rule.h"

#include <cmath>

namespace rmc::lab {

std::string FaultRule::Check() const {
  if (count < 0) return "count: must be 0 or more";
  if (!(probability >= 0.0 && probability <= 1.0)) return "probability: must be 0 to 1";
  if (after < 0) return "after: must be 0 or more";
  return "";
}

bool FaultStream::Next() {
  ++events_;
  if (hits_ >= rule_.count || events_ - after_events_ <= rule_.after) return false;
  // A draw for every event that may be hit, also at probability 1, so that the same seed gives the same hits
  // whatever the probability of the rule.
  const bool hit = std::uniform_real_distribution<double>(0.0, 1.0)(random_) < rule_.probability;
  if (hit) ++hits_;
  return hit;
}

void FaultStream::Rearm(const FaultRule& rule) {
  rule_ = rule;
  hits_ = 0;
  after_events_ = events_;
}

}  // namespace rmc::lab
