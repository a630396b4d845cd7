// tools/finite_output.h: the last check before a tool prints its numbers finds every non-finite one, wherever it
// sits in the document, and lets the nulls a tool writes on purpose pass (issue 12: fk printed inf as JSON null).
#include "../tools/finite_output.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

namespace rmc {
namespace {

using ::testing::HasSubstr;

nlohmann::json FkLike(double x) {
  return {{"robot", "crs_a465"},
          {"within_limits", true},
          {"truth_file", nullptr},
          {"flange", {{"position", {0.1, -0.2, x}}, {"rotation", {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}}}}},
          {"joint_origins", nlohmann::json::array({{0, 0, 0}, {1, 2, 3}})}};
}

TEST(FiniteOutputTest, FindsTheFirstNonFiniteNumberByItsPath) {
  EXPECT_EQ(cli::NonFinitePath(FkLike(0.3)), "");
  EXPECT_EQ(cli::NonFinitePath(FkLike(std::numeric_limits<double>::infinity())), "flange.position[2]");
  EXPECT_EQ(cli::NonFinitePath(FkLike(-std::numeric_limits<double>::infinity())), "flange.position[2]");
  EXPECT_EQ(cli::NonFinitePath(FkLike(std::numeric_limits<double>::quiet_NaN())), "flange.position[2]");
  nlohmann::json rotation = FkLike(0.3);
  rotation["flange"]["rotation"][1][0] = std::nan("");
  EXPECT_EQ(cli::NonFinitePath(rotation), "flange.rotation[1][0]");
  EXPECT_EQ(cli::NonFinitePath(nlohmann::json(std::nan(""))), "(value)");
  // What JSON would have printed: null, indistinguishable from a value left out on purpose.
  EXPECT_EQ(FkLike(std::nan("")).dump().find("null,") != std::string::npos, true);
}

TEST(FiniteOutputTest, RequireFiniteFailsNamingTheValue) {
  EXPECT_NO_THROW(cli::RequireFinite(FkLike(0.3), "fk"));
  try {
    cli::RequireFinite(FkLike(std::numeric_limits<double>::infinity()), "fk");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("fk: flange.position[2] is not a finite number"));
  }
}

}  // namespace
}  // namespace rmc
