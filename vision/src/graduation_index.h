// Which graduation the ruler measurement (ruler_measurement.h) is looking at: from where it is expected to be and
// from the lengths of the graduations in view (a major mark every 10, a mid mark every 5). Private to the vision
// library.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rmc/vision/ruler_spec.h"

namespace rmc::vision::detail {

// A graduation in view, numbered relative to the one the index is wanted for (0), and its length as read from the
// image (one of the ruler's graduation lengths, metres).
struct LengthObservation {
  int relative = 0;
  double length_m = 0.0;
};

struct IndexDecision {
  bool ok = false;
  std::string problem;
  int index = 0;
  int period = 0;  // 0: absolute; > 0: index is known only modulo period, in [0, period)
  std::string note;  // how it was decided
};

// The period of the ruler's pattern of lengths (10 for majors every 10 and mids every 5), 0 when all are alike.
int MarkPeriod(const RulerSpec& ruler);

// `expected_index`: where graduation 0 of the observations is expected, as a real number (the prior position over
// the pitch). With it, the index is the only graduation within half the mark period less half a pitch (4.5 with a
// major every 10) of it that agrees with every observed length; or, when several agree there (the lengths that can
// be read repeat more often than the period, or tell nothing), the graduation nearest to it if that is within 0.4
// and agrees. Without it, the index modulo the mark period, when the lengths in view allow only one.
IndexDecision DecideGraduationIndex(const RulerSpec& ruler, const std::vector<LengthObservation>& observations,
                                    std::optional<double> expected_index);

}  // namespace rmc::vision::detail
