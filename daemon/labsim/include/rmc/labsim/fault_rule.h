// When an injected fault hits: a rule over a stream of events (frames asked for, capture requests), reproducible
// from a seed, so that a test or a run with faults can be repeated exactly.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace rmc::lab {

struct FaultRule {
  int count = 0;             // at most this many events are hit; 0: the fault is off
  double probability = 1.0;  // each event that may be hit is, with this probability
  int after = 0;             // the first `after` events are never hit

  // Empty when usable, otherwise what is wrong ("probability: must be 0 to 1").
  std::string Check() const;
};

// A rule applied to its events in order.
class FaultStream {
 public:
  FaultStream() = default;
  FaultStream(FaultRule rule, uint64_t seed) : rule_(rule), random_(seed) {}

  // Whether the next event is hit; counts it either way.
  bool Next();
  // Replaces the rule from now on (at run time); the events seen so far are kept, the hits start again from 0.
  void Rearm(const FaultRule& rule);

  int events() const { return events_; }
  int hits() const { return hits_; }

 private:
  FaultRule rule_;
  std::mt19937_64 random_{1};
  int events_ = 0;
  int hits_ = 0;
  int after_events_ = 0;  // events_ when the rule was (re)armed
};

}  // namespace rmc::lab
