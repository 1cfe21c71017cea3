// SPDX-License-Identifier: Apache-2.0
#include "host/common/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace vkt {

bool Progress::enabled() {
  const char* env = std::getenv("VKTERRAIN_PROGRESS");
  if (env && std::strcmp(env, "0") == 0) return false;
  if (env && std::strcmp(env, "1") == 0) return true;
  return isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, size_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      active_(enabled()),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() {
  if (active_ && done_ > 0) {
    update(total_);
    std::fputc('\n', stderr);
  }
}

void Progress::update(size_t done) {
  done_ = done;
  if (!active_) return;
  auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  double seconds = std::chrono::duration<double>(now - start_).count();
  double pct = total_ ? 100.0 * double(done) / double(total_) : 100.0;
  double rate = seconds > 0 ? double(done) / seconds : 0.0;
  char eta[32] = "";
  if (rate > 0 && done < total_)
    std::snprintf(eta, sizeof eta, "  ETA %.0f s", double(total_ - done) / rate);
  std::fprintf(stderr, "\r%s %5.1f%%  %.1f %s/s%s   ", label_.c_str(), pct, rate, unit_.c_str(),
               eta);
  std::fflush(stderr);
}

}  // namespace vkt
