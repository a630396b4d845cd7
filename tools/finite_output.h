// The last check before a tool writes its numbers (docs/cli.md, "Exit codes"): no tool prints inf or nan, and none
// prints a JSON null where a number went non-finite (nlohmann::json writes inf and nan as null, which a reader
// takes for "no value"). A non-finite result is a failure of the tool, never an answer: exit 1, loudly.
// Header-only, like cli_common.h.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace rmc::cli {

// The path ("parameters[3].sigma") of the first number of `j` that is not finite, or "" when every number is.
// The nulls a tool puts in on purpose ("no truth file") are not numbers and pass.
inline std::string NonFinitePath(const nlohmann::json& j, const std::string& path = "") {
  if (j.is_number_float()) return std::isfinite(j.get<double>()) ? "" : (path.empty() ? "(value)" : path);
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string found = NonFinitePath(it.value(), path.empty() ? it.key() : path + "." + it.key());
      if (!found.empty()) return found;
    }
  }
  if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k) {
      const std::string found = NonFinitePath(j[k], path + "[" + std::to_string(k) + "]");
      if (!found.empty()) return found;
    }
  }
  return "";
}

// Throws std::runtime_error (exit 1 through RunReporting) when `j`, the numbers a tool is about to write (as JSON or
// as text), holds one that is not finite. `what` names the output in the message.
inline void RequireFinite(const nlohmann::json& j, const std::string& what) {
  const std::string path = NonFinitePath(j);
  if (path.empty()) return;
  throw std::runtime_error(what + ": " + path + " is not a finite number (inf or nan); nothing is printed, since " +
                           "such a result is no answer (please report it, with the input files)");
}

}  // namespace rmc::cli
