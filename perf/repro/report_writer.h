// SPDX-License-Identifier: Apache-2.0
// The one writer of the experiments' tables and plots (issue 17): Markdown pipe tables (bench
// table1, bench quality, the striper report) and self-contained SVG pictures (000 Fig. 4, the
// update rule's Pareto plane, the striper's sequence bars). Numbers are formatted by the caller,
// with format() (printf) or streamed() (as std::ostream prints a double), so that every table and
// plot keeps the digits it had before the writer existed.
//
//   MarkdownTable t({"scene", "cells"});
//   t.row({"urban", format("%llu", n)});
//   std::string md = t.str();        // "| scene | cells |\n|---|---|\n| urban | 40000 |\n"
//
//   Svg svg(640, 440, 12, /*white_page=*/true);
//   svg.line(svg_element("line", {{"x1", streamed(70)}, {"y1", "380"}, ...}));
//   svg.line(svg_element("text", {{"x", "10"}, {"y", "20"}}, title));   // text is escaped
//   std::string picture = svg.str();                               // ends "</svg>\n"
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace vkt::experiments {

// printf into a string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
// A double as `std::ostream << v` writes it (6 significant digits, no trailing zeros).
std::string streamed(double v);

// A Markdown pipe table: the header row, a rule, then the rows. Cells are written as given, an
// empty one as "| |". The rule is |---|---| (Compact) or | --- | --- | (Spaced, as the fusion
// tables and perf/tables.py write it).
class MarkdownTable {
 public:
  enum class Rule { Compact, Spaced };
  explicit MarkdownTable(std::vector<std::string> header, Rule rule = Rule::Compact);
  // Throws std::invalid_argument when the row's cell count is not the header's.
  MarkdownTable& row(const std::vector<std::string>& cells);
  const std::string& str() const { return text_; }

 private:
  size_t columns_;
  std::string text_;
};

struct SvgAttr {
  std::string_view name;
  std::string value;  // escaped when written
};
using SvgAttrs = std::vector<SvgAttr>;

// <tag a="v" .../>
std::string svg_element(std::string_view tag, const SvgAttrs& attrs);
// <tag a="v" ...>text</tag>, the text escaped (&, <, >).
std::string svg_element(std::string_view tag, const SvgAttrs& attrs, std::string_view text);
// <tag a="v" ...>children</tag>, the children (elements made by svg_element) as they are.
std::string svg_parent(std::string_view tag, const SvgAttrs& attrs, std::string_view children);

// An SVG document: <svg xmlns width height font-family="sans-serif" font-size>, a white page
// first when asked, then the lines given, then </svg>.
class Svg {
 public:
  Svg(double width, double height, int font_size, bool white_page);
  // One line of the file: one element, or several that belong together (a legend entry).
  Svg& line(std::string_view elements);
  std::string str() const { return text_ + "</svg>\n"; }

 private:
  std::string text_;
};

}  // namespace vkt::experiments
