// SPDX-License-Identifier: Apache-2.0
// Profiler: named regions timed on the GPU (timestamp queries written by a CommandList) or on
// the CPU (CpuScope), aggregated into a per-pass table and exportable as a Chrome trace
// (chrome://tracing, Perfetto: "ui.perfetto.dev" opens the JSON file).
#pragma once
#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vkt {

struct PassStats {
  std::string name;
  uint64_t calls = 0;
  double total_ms = 0;
  double max_ms = 0;
  double mean_ms() const { return calls ? total_ms / double(calls) : 0.0; }
};

struct TraceEvent {
  std::string name;
  std::string track;  // "gpu" or "cpu"
  double start_ms;    // since the profiler was created
  double duration_ms;
};

class Profiler {
 public:
  Profiler();
  // keep_events false: the pass table only, no trace events (a classifier's own profiler, read
  // per scan and zeroed: nothing allocated once every pass has been seen).
  explicit Profiler(bool keep_events);

  // Milliseconds since this profiler was created (steady clock).
  double now_ms() const;
  void record(const std::string& name, double start_ms, double duration_ms,
              const std::string& track = "cpu");
  void clear();
  // Every pass's figures back to 0, the passes (their names) kept, the events cleared: a loop
  // that records the same passes each round then allocates nothing (clear() frees the names).
  void zero();

  // In order of first appearance.
  const std::vector<PassStats>& passes() const { return passes_; }
  const std::vector<TraceEvent>& events() const { return events_; }

  // "pass  calls  total ms  mean ms  max ms", one line per pass.
  void print_table(std::ostream& out) const;
  nlohmann::json passes_json() const;  // [{name, calls, total_ms, mean_ms, max_ms}, ...]
  void write_trace(const std::string& path) const;  // throws on I/O failure

  // Times a CPU region: { Profiler::CpuScope s(profiler, "binning"); ... }. A null profiler
  // makes it a no-op, so algorithms can take an optional Profiler*.
  class CpuScope {
   public:
    CpuScope(Profiler* profiler, std::string name);
    ~CpuScope();
    CpuScope(const CpuScope&) = delete;
    CpuScope& operator=(const CpuScope&) = delete;

   private:
    Profiler* profiler_;
    std::string name_;
    double start_;
  };

 private:
  std::chrono::steady_clock::time_point origin_;
  std::vector<PassStats> passes_;
  std::vector<TraceEvent> events_;
  bool keep_events_ = true;
};

}  // namespace vkt
