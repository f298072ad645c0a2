// Plots through gnuplot (lib/metrics/plot): an SVG with the title and one line per series, columns and extensions
// checked before gnuplot runs, and a missing gnuplot named with its Debian package.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "metrics/plot.hpp"
#include "metrics/table.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::metrics;

namespace {

Table levels() {
  Table t;
  t.columns = {"level", "kind", "success"};
  for (int l = 1; l <= 4; ++l) {
    t.add({l, "flat", Cell(1.0 - 0.05 * l)});
    t.add({l, "stairs-up", Cell(1.0 - 0.2 * l)});
  }
  return t;
}

PlotSpec spec_to(const std::string& output) {
  PlotSpec s;
  s.output = output;
  s.title = "Success by level";
  s.xlabel = "level";
  s.ylabel = "success";
  s.x = "level";
  s.y = "success";
  s.series = {"kind"};
  return s;
}

bool have_gnuplot() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

}  // namespace

TEST(MetricsPlot, ExtensionsAndColumnsAreCheckedFirst) {
  const std::string dir = test::temp_dir("plot_checks");
  EXPECT_EQ(test::error_of<std::exception>([&] { plot(levels(), spec_to(dir + "/fig.pdf")); }),
            dir + "/fig.pdf: plot file must end in .png or .svg");
  EXPECT_THROW(plot(levels(), spec_to(dir + "/fig.pdf")), UsageError);
  PlotSpec s = spec_to(dir + "/fig.svg");
  s.series = {"terrain"};
  EXPECT_EQ(test::error_of<std::exception>([&] { plot(levels(), s); }), "plot: no column 'terrain' in the table");
  EXPECT_FALSE(std::filesystem::exists(dir + "/fig.svg"));
  std::filesystem::remove_all(dir);
}

TEST(MetricsPlot, AnSvgWithTheTitleAndOneLinePerSeries) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian package gnuplot-nox)";
  const std::string dir = test::temp_dir("plot_svg");
  const std::string out = dir + "/levels.svg";
  plot(levels(), spec_to(out));
  const std::string svg = test::read_file(out);
  ASSERT_FALSE(svg.empty());
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("Success by level"), std::string::npos);
  EXPECT_NE(svg.find("stairs-up"), std::string::npos);
  EXPECT_NE(svg.find(">flat<"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(MetricsPlot, AMissingGnuplotIsNamedWithItsPackage) {
  const char* path = std::getenv("PATH");
  const std::string saved = path ? path : "";
  const std::string dir = test::temp_dir("plot_nognuplot");
  ::setenv("PATH", dir.c_str(), 1);  // an empty directory: no gnuplot on the path
  const std::string e = test::error_of<std::exception>([&] { plot(levels(), spec_to(dir + "/fig.png")); });
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(e, "plot: gnuplot not found: install the Debian package 'gnuplot-nox'");
  EXPECT_FALSE(std::filesystem::exists(dir + "/fig.png"));
  std::filesystem::remove_all(dir);
}
