#include "graduation_index.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace rmc::vision::detail {

namespace {

// How far off the prior alone may be to decide: below half a pitch, with a margin for the measured along offset's
// error and the prior's own.
constexpr double kPriorAloneMaxPitches = 0.4;

bool Agrees(const RulerSpec& ruler, const std::vector<LengthObservation>& observations, int index) {
  for (const LengthObservation& seen : observations) {
    if (GraduationLength(ruler, index + seen.relative) != seen.length_m) return false;
  }
  return true;
}

}  // namespace

int MarkPeriod(const RulerSpec& ruler) {
  const int major = ruler.major_every > 0 && ruler.major_length_m != ruler.minor_length_m ? ruler.major_every : 0;
  const int mid = ruler.mid_every > 0 && ruler.mid_length_m != ruler.minor_length_m ? ruler.mid_every : 0;
  if (major > 0 && mid > 0) return std::lcm(major, mid);
  return major > 0 ? major : mid;
}

IndexDecision DecideGraduationIndex(const RulerSpec& ruler, const std::vector<LengthObservation>& observations,
                                    std::optional<double> expected_index) {
  IndexDecision out;
  const int period = MarkPeriod(ruler);
  if (!expected_index) {
    if (period == 0) {
      out.problem = "no prior position and no marks to tell the graduations apart";
      return out;
    }
    std::vector<int> agreeing;
    for (int residue = 0; residue < period; ++residue) {
      if (Agrees(ruler, observations, residue)) agreeing.push_back(residue);
    }
    if (agreeing.size() != 1) {
      out.problem = agreeing.empty() ? "the graduation lengths in view fit no position on the ruler"
                                     : "the graduation lengths in view fit " + std::to_string(agreeing.size()) +
                                           " positions in every " + std::to_string(period) +
                                           " graduations, and no prior position was given";
      return out;
    }
    out.ok = true;
    out.index = agreeing.front();
    out.period = period;
    out.note = "from the marks in view, modulo " + std::to_string(period) + " (no prior position)";
    return out;
  }

  // The prior is trusted in two ways (ruler_measurement.h, MeasurementPrior::axis_x_m). (1) Up to half the mark
  // period less half a pitch off (4.5 pitches with a major every 10) when the marks in view leave one graduation
  // within that reach: the truth is within it, so that one is the truth. The marks that can be read may repeat more
  // often than the period (with only minor and longer told apart, the lab ruler's repeat every 5): then two or more
  // agree within the reach and the marks do not decide, however much nearer to the prior one of them is; a rule on
  // which is nearer would take a prior 3 pitches off for one 2 pitches off the other way. (2) Up to 0.4 pitch off:
  // the graduation nearest the prior, when the marks agree with it (or tell nothing). Nothing else is decided.
  const double expected = *expected_index;
  const int rounded = static_cast<int>(std::lround(expected));
  const double mark_reach = period > 0 ? 0.5 * period - 0.5 : 0.0;
  std::vector<int> within_reach;
  int graduations_in_reach = 0;
  if (period > 0) {
    for (int k = static_cast<int>(std::ceil(expected - mark_reach)); k <= expected + mark_reach; ++k) {
      ++graduations_in_reach;
      if (Agrees(ruler, observations, k)) within_reach.push_back(k);
    }
  }
  // The marks in view rule some graduations out (else they tell nothing).
  const bool informative = static_cast<int>(within_reach.size()) < graduations_in_reach;
  std::ostringstream note;
  if (within_reach.size() == 1) {
    out.index = within_reach.front();
    note << "from the prior position and the marks in view";
    if (out.index != rounded) note << " (which moved the prior by " << out.index - rounded << " graduations)";
  } else if (std::abs(expected - rounded) <= kPriorAloneMaxPitches && Agrees(ruler, observations, rounded)) {
    out.index = rounded;
    note << "from the prior position";
    if (informative) {
      note << " (the marks in view agree, and with " << within_reach.size() - 1 << " other graduations within "
           << mark_reach << " pitches)";
    }
  } else {
    std::ostringstream problem;
    problem.precision(2);
    problem << std::fixed;
    if (period > 0 && within_reach.empty()) {
      problem << "the graduation lengths in view fit no graduation within " << mark_reach << " pitches of the expected "
              << rounded << " (a mark hidden or misread?)";
    } else if (informative) {
      problem << "graduations";
      for (std::size_t i = 0; i < within_reach.size(); ++i) {
        problem << (i == 0 ? " " : i + 1 == within_reach.size() ? " and " : ", ") << within_reach[i];
      }
      problem << (within_reach.size() == 2 ? " both" : " all") << " fit the marks in view within " << mark_reach
              << " pitches of the expected " << expected << ", which is not within " << kPriorAloneMaxPitches
              << " pitch of one of them";
    } else {
      problem << "the prior position is " << std::abs(expected - rounded)
              << " pitch from a graduation and no mark in view decides";
    }
    out.problem = problem.str();
    return out;
  }
  out.ok = true;
  out.note = note.str();
  return out;
}

}  // namespace rmc::vision::detail
