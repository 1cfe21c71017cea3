// SPDX-License-Identifier: Apache-2.0
// A progress line on stderr ("label  42%  1234.5 items/s  ETA 12 s") for long work, shown only when
// stderr is a terminal, so logs and CI output stay quiet.
#pragma once
#include <chrono>
#include <cstddef>
#include <string>

namespace vkt {

class Progress {
 public:
  Progress(std::string label, size_t total, std::string unit = "items");
  ~Progress();  // finishes the line
  void update(size_t done);
  void advance(size_t by = 1) { update(done_ + by); }
  static bool enabled();  // stderr is a terminal (and VKTERRAIN_PROGRESS is not 0)

 private:
  std::string label_, unit_;
  size_t total_, done_ = 0;
  bool active_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace vkt
