// SPDX-License-Identifier: Apache-2.0
#include "runtime/profiler.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace vkt {

Profiler::Profiler() : origin_(std::chrono::steady_clock::now()) {}
Profiler::Profiler(bool keep_events) : Profiler() { keep_events_ = keep_events; }

double Profiler::now_ms() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - origin_)
      .count();
}

void Profiler::record(const std::string& name, double start_ms, double duration_ms,
                      const std::string& track) {
  PassStats* stats = nullptr;
  for (auto& p : passes_) {
    if (p.name == name) stats = &p;
  }
  if (!stats) {
    passes_.push_back({name});
    stats = &passes_.back();
  }
  stats->calls += 1;
  stats->total_ms += duration_ms;
  if (duration_ms > stats->max_ms) stats->max_ms = duration_ms;
  // Bounded so that a long run does not grow without limit; the table keeps every call.
  if (keep_events_ && events_.size() < 200000)
    events_.push_back({name, track, start_ms, duration_ms});
}

void Profiler::clear() {
  passes_.clear();
  events_.clear();
}

void Profiler::zero() {
  for (PassStats& p : passes_) p.calls = 0, p.total_ms = p.max_ms = 0;
  events_.clear();
}

void Profiler::print_table(std::ostream& out) const {
  char line[256];
  std::snprintf(line, sizeof line, "%-28s %8s %12s %10s %10s\n", "pass", "calls", "total ms",
                "mean ms", "max ms");
  out << line;
  for (const auto& p : passes_) {
    std::snprintf(line, sizeof line, "%-28s %8llu %12.3f %10.4f %10.4f\n", p.name.c_str(),
                  static_cast<unsigned long long>(p.calls), p.total_ms, p.mean_ms(), p.max_ms);
    out << line;
  }
}

nlohmann::json Profiler::passes_json() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : passes_) {
    list.push_back({{"name", p.name},
                    {"calls", p.calls},
                    {"total_ms", p.total_ms},
                    {"mean_ms", p.mean_ms()},
                    {"max_ms", p.max_ms}});
  }
  return list;
}

void Profiler::write_trace(const std::string& path) const {
  // Chrome trace event format: complete events ("ph": "X"), times in microseconds.
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : events_) {
    events.push_back({{"name", e.name},
                      {"cat", e.track},
                      {"ph", "X"},
                      {"pid", 1},
                      {"tid", e.track == "gpu" ? 2 : 1},
                      {"ts", e.start_ms * 1000.0},
                      {"dur", e.duration_ms * 1000.0}});
  }
  events.push_back(
      {{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", 1}, {"args", {{"name", "cpu"}}}});
  events.push_back(
      {{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", 2}, {"args", {{"name", "gpu"}}}});
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write trace file " + path);
  out << nlohmann::json{{"traceEvents", events}, {"displayTimeUnit", "ms"}}.dump() << "\n";
  if (!out) throw std::runtime_error("cannot write trace file " + path);
}

Profiler::CpuScope::CpuScope(Profiler* profiler, std::string name)
    : profiler_(profiler), name_(std::move(name)), start_(profiler ? profiler->now_ms() : 0) {}

Profiler::CpuScope::~CpuScope() {
  if (profiler_) profiler_->record(name_, start_, profiler_->now_ms() - start_, "cpu");
}

}  // namespace vkt
