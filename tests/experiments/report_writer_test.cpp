// SPDX-License-Identifier: Apache-2.0
// The experiments' one table and plot writer (perf/repro/report_writer.h) and the figures made
// with it: exact text for small inputs, escaping, a row of the wrong width rejected.
#include "perf/repro/report_writer.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "perf/repro/pareto_plot.h"

namespace vkt::experiments {
namespace {

TEST(ReportWriterTest, MarkdownTable) {
  MarkdownTable t({"scene", "cells", "recall"});
  t.row({"urban", format("%llu", 40000ull), format("%.1f %%", 91.25)});
  t.row({"rural", "7", ""});
  EXPECT_EQ(t.str(),
            "| scene | cells | recall |\n|---|---|---|\n| urban | 40000 | 91.2 % |\n"
            "| rural | 7 | |\n");
  MarkdownTable spaced({"", "asphalt"}, MarkdownTable::Rule::Spaced);
  spaced.row({"camera", "91.0 %"});
  EXPECT_EQ(spaced.str(), "| | asphalt |\n| --- | --- |\n| camera | 91.0 % |\n");
}

TEST(ReportWriterTest, MarkdownRowOfTheWrongWidthIsRejected) {
  MarkdownTable t({"a", "b"});
  EXPECT_THROW(t.row({"1"}), std::invalid_argument);
  EXPECT_THROW(t.row({"1", "2", "3"}), std::invalid_argument);
  EXPECT_THROW(MarkdownTable({}), std::invalid_argument);
}

TEST(ReportWriterTest, NumbersAsStreamedAndPrinted) {
  EXPECT_EQ(streamed(640), "640");
  EXPECT_EQ(streamed(2.5), "2.5");
  EXPECT_EQ(streamed(1.0 / 3), "0.333333");
  EXPECT_EQ(streamed(1234567.0), "1.23457e+06");
  EXPECT_EQ(format("%.1f,%.1f", 70.0, 380.04), "70.0,380.0");
  // Longer than any fixed buffer the hand-written tables used (512 bytes).
  EXPECT_EQ(format("%s", std::string(1000, 'x').c_str()).size(), 1000u);
}

TEST(ReportWriterTest, SvgDocumentAndEscaping) {
  Svg svg(100, 50, 12, true);
  svg.line(svg_element("line", {{"x1", streamed(1.5)}, {"stroke", "black"}}));
  svg.line(svg_element("rect", {{"fill", "red"}}) +
           svg_element("text", {{"x", "3"}}, "a < b & \"c\""));
  svg.line(svg_parent("circle", {{"r", "4"}}, svg_element("title", {}, "n=2")));
  svg.line(svg_element("text", {{"transform", "say \"<\""}}, ""));
  EXPECT_EQ(svg.str(),
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"50\" "
            "font-family=\"sans-serif\" font-size=\"12\">\n"
            "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
            "<line x1=\"1.5\" stroke=\"black\"/>\n"
            "<rect fill=\"red\"/><text x=\"3\">a &lt; b &amp; \"c\"</text>\n"
            "<circle r=\"4\"><title>n=2</title></circle>\n"
            "<text transform=\"say &quot;&lt;&quot;\"></text>\n"
            "</svg>\n");
  EXPECT_EQ(Svg(10, 20, 13, false).str(),
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"20\" "
            "font-family=\"sans-serif\" font-size=\"13\">\n</svg>\n");
}

TEST(ReportWriterTest, ParetoPlotMarksTheFrontAndTheChoice) {
  // Terrain 0 then 1 with one planted error: n = 1 follows every error, n = 3 at eta 0.6 does not.
  std::vector<int32_t> truth(16, 0), predicted(16, 0);
  for (int i = 8; i < 16; ++i) truth[i] = predicted[i] = 1;
  predicted[4] = 1;
  auto search = classify::pareto_search(predicted, truth, 4, {0.5, 0.75, 1.0});
  std::string svg = pareto_svg(search);
  size_t points = 0;
  for (size_t at = 0; (at = svg.find("<title>n=", at)) != std::string::npos; ++at) ++points;
  EXPECT_EQ(points, search.all.size());
  const auto& c = search.all[search.chosen];
  EXPECT_NE(svg.find("blue ring: chosen n=" + std::to_string(c.n) + " eta=" + streamed(c.eta)),
            std::string::npos);
  size_t red = 0;
  for (size_t at = 0; (at = svg.find("fill=\"#d62728\"", at)) != std::string::npos; ++at) ++red;
  EXPECT_EQ(red, search.pareto.size());
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
}

}  // namespace
}  // namespace vkt::experiments
