// SPDX-License-Identifier: Apache-2.0
#include "perf/repro/report_writer.h"

#include <cstdarg>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace vkt::experiments {
namespace {

std::string escaped(std::string_view s, bool attribute) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += attribute ? "&quot;" : "\""; break;
      default: out += c;
    }
  }
  return out;
}

std::string open_tag(std::string_view tag, const SvgAttrs& attrs) {
  std::string s = "<" + std::string(tag);
  for (const auto& a : attrs)
    s += " " + std::string(a.name) + "=\"" + escaped(a.value, true) + "\"";
  return s;
}

}  // namespace

std::string format(const char* fmt, ...) {
  va_list args, again;
  va_start(args, fmt);
  va_copy(again, args);
  int n = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  if (n < 0) {
    va_end(again);
    throw std::invalid_argument(std::string("format: bad format \"") + fmt + "\"");
  }
  std::string s(size_t(n) + 1, '\0');
  std::vsnprintf(s.data(), s.size(), fmt, again);
  va_end(again);
  s.resize(size_t(n));
  return s;
}

std::string streamed(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

MarkdownTable::MarkdownTable(std::vector<std::string> header, Rule rule) : columns_(header.size()) {
  if (header.empty()) throw std::invalid_argument("Markdown table: no column");
  row(header);
  text_ += "|";
  for (size_t i = 0; i < columns_; ++i) text_ += rule == Rule::Compact ? "---|" : " --- |";
  text_ += "\n";
}

MarkdownTable& MarkdownTable::row(const std::vector<std::string>& cells) {
  if (cells.size() != columns_)
    throw std::invalid_argument("Markdown table: a row of " + std::to_string(cells.size()) +
                                " cells under " + std::to_string(columns_) + " columns");
  for (const auto& c : cells) text_ += c.empty() ? "| " : "| " + c + " ";
  text_ += "|\n";
  return *this;
}

std::string svg_element(std::string_view tag, const SvgAttrs& attrs) {
  return open_tag(tag, attrs) + "/>";
}

std::string svg_element(std::string_view tag, const SvgAttrs& attrs, std::string_view text) {
  return svg_parent(tag, attrs, escaped(text, false));
}

std::string svg_parent(std::string_view tag, const SvgAttrs& attrs, std::string_view children) {
  return open_tag(tag, attrs) + ">" + std::string(children) + "</" + std::string(tag) + ">";
}

Svg::Svg(double width, double height, int font_size, bool white_page) {
  text_ = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + streamed(width) + "\" height=\"" +
          streamed(height) + "\" font-family=\"sans-serif\" font-size=\"" +
          std::to_string(font_size) + "\">\n";
  if (white_page)
    line(svg_element("rect", {{"width", "100%"}, {"height", "100%"}, {"fill", "white"}}));
}

Svg& Svg::line(std::string_view elements) {
  text_ += elements;
  text_ += '\n';
  return *this;
}

}  // namespace vkt::experiments
