// The report as a browser shows it: a small solve's report is rendered by headless Chromium (Debian's chromium
// package); every plot of the DOM Chromium built must be there and carry its data marks, and the screenshot must
// not be blank. Skipped, saying so, where chromium is not installed (scripts/debian-packages.txt lists it).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "rmc/report/calibration_report.h"
#include "test_files.h"
#include "test_report_fixtures.h"

namespace rmc::report {
namespace {

using testing::CountOccurrences;
using testing::ShellQuote;

bool HaveChromium() { return std::system("command -v chromium >/dev/null 2>&1") == 0; }

// The <svg> elements of a document, each from "<svg" to its "</svg>" (the report does not nest them).
std::vector<std::string> SvgElements(const std::string& document) {
  std::vector<std::string> out;
  for (size_t at = document.find("<svg"); at != std::string::npos; at = document.find("<svg", at + 1)) {
    const size_t end = document.find("</svg>", at);
    if (end == std::string::npos) break;
    out.push_back(document.substr(at, end - at));
  }
  return out;
}

// Width and height from a PNG's IHDR chunk; 0 x 0 when it is not a PNG.
std::pair<uint32_t, uint32_t> PngSize(const std::string& png) {
  if (png.size() < 24 || png.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return {0, 0};
  auto big_endian = [&](size_t at) {
    uint32_t value = 0;
    for (size_t k = 0; k < 4; ++k) value = (value << 8) | static_cast<unsigned char>(png[at + k]);
    return value;
  };
  return {big_endian(16), big_endian(20)};
}

class ReportChromium : public testing::FolderTest {
 protected:
  ReportChromium() : FolderTest("rmc_test_report_chromium_") {}

  // Runs headless Chromium on file `page` with `arguments`, its own profile in the test's folder (so that tests in
  // parallel do not share one); true when it exits 0.
  bool Chromium(const std::string& arguments, const std::string& page, const std::string& stdout_path) {
    const std::string command = "timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
                                "--user-data-dir=" + ShellQuote(Path("profile")) + " " + arguments + " " +
                                ShellQuote("file://" + page) + " >" + ShellQuote(stdout_path) + " 2>" +
                                ShellQuote(Path("chromium.err"));
    return std::system(command.c_str()) == 0;
  }
};

TEST_F(ReportChromium, EveryPlotIsRenderedWithItsDataAndTheScreenshotIsNotBlank) {
  if (!HaveChromium()) GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";
  const ReportInputs inputs = testing::SmallReportInputs();
  ASSERT_TRUE(inputs.result.success) << inputs.result.message;
  const std::string dir = Path("report");
  WriteCalibrationReport(inputs, dir);
  const std::string page = dir + "/index.html";

  ASSERT_TRUE(Chromium("--dump-dom", page, Path("dom.html"))) << Read(Path("chromium.err"));
  const std::string dom = Read(Path("dom.html"));
  const std::vector<std::string> plots = SvgElements(dom);
  // Two views of the placements, three residual bar charts and six histograms, two deviation charts, the spectrum,
  // the heat map, two validation charts: the browser's DOM has every one the file has.
  ASSERT_EQ(plots.size(), 17u) << dom.substr(0, 2000);
  EXPECT_EQ(SvgElements(Read(page)).size(), plots.size());
  for (size_t k = 0; k < plots.size(); ++k) {
    EXPECT_GT(CountOccurrences(plots[k], "class=\"mark\""), 0) << "plot " << k + 1 << " has no data marks:\n"
                                                    << plots[k].substr(0, 400);
  }
  // Marks that can be counted from the inputs: the heat map has a cell per pair of identified parameters, the
  // validation plot a point per configuration and model, the placement views an arm and a ruler per placement.
  int identified = 0;
  for (const ParameterEstimate& p : inputs.result.parameters) identified += p.identifiable ? 1 : 0;
  int heat_map_cells = -1, validation_points = -1;
  for (const std::string& plot : plots) {
    if (plot.find("Correlation of the identified") != std::string::npos) {
      heat_map_cells = CountOccurrences(plot, "<rect class=\"mark\"");
    }
    if (plot.find("per validation configuration") != std::string::npos) {
      validation_points = CountOccurrences(plot, "<circle class=\"mark\"");
    }
  }
  EXPECT_EQ(heat_map_cells, identified * identified);
  EXPECT_EQ(validation_points, 2 * inputs.validation->configurations);
  // Per placement: the camera path, the arm and the ruler as lines.
  EXPECT_EQ(CountOccurrences(plots[0], "<polyline class=\"mark\""), 3 * 3);

  // Blank pages compress to almost nothing: the report's screenshot must be many times a blank one's size.
  const std::string blank = Write("blank.html", "<!DOCTYPE html><html><body></body></html>");
  ASSERT_TRUE(Chromium("--window-size=1280,2400 --screenshot=" + ShellQuote(Path("blank.png")), blank, Path("out.txt")))
      << Read(Path("chromium.err"));
  ASSERT_TRUE(Chromium("--window-size=1280,2400 --screenshot=" + ShellQuote(Path("report.png")), page, Path("out.txt")))
      << Read(Path("chromium.err"));
  const std::string shot = Read(Path("report.png"));
  EXPECT_EQ(PngSize(shot), std::make_pair(1280u, 2400u));
  const size_t blank_size = Read(Path("blank.png")).size();
  EXPECT_GT(blank_size, 0u);
  EXPECT_GT(shot.size(), 10 * blank_size) << "the screenshot looks blank: " << shot.size() << " bytes, a blank page "
                                          << blank_size;
}

}  // namespace
}  // namespace rmc::report
