// SPDX-License-Identifier: Apache-2.0
// Issue 30 item 3: a many-scan `vkterrain classify` stopped by a real SIGINT or SIGTERM (the
// binary forked and exec'd, the signal sent while it runs) exits 128 + the signal, says what it
// did and leaves no half-written output; `--resume` does the rest, and the result equals an
// uninterrupted run byte for byte, even when the resumed part ran on the other path.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>
#include <vector>

#include "tests/support/vk_test.h"

namespace vkt {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// bin/vkterrain with `args`, stdout and stderr to out/err; SIGINT and SIGTERM at their defaults
// in the child whatever the test process inherited (ctest may run with SIGINT ignored).
pid_t spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  const std::string bin = test::bin_dir() + "/vkterrain";
  std::vector<char*> argv{const_cast<char*>(bin.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(nullptr);  // else the child's freopen writes our buffered lines a second time
  const pid_t pid = fork();
  if (pid == 0) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// Scans whose labels.npy is in place under `out`.
size_t finished(const std::string& out) {
  size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec))
    n += fs::exists(e.path() / "labels.npy", ec) ? 1 : 0;
  return n;
}

struct Stopped {
  int exit_code = -1;
  double stop_ms = 0;  // from the signal to the exit
  size_t done_before = 0;
};

// Runs classify, waits until `after` more scans than `start` are finished, sends `sig` and waits
// for the exit.
Stopped run_and_stop(const std::vector<std::string>& args, const std::string& out, size_t after,
                     int sig, const std::string& log) {
  const size_t start = finished(out);
  const pid_t pid = spawn(args, log + ".out", log + ".err");
  EXPECT_GT(pid, 0);
  Stopped s;
  const auto limit = Clock::now() + std::chrono::minutes(5);
  while (finished(out) < start + after && Clock::now() < limit) {
    if (waitpid(pid, nullptr, WNOHANG) == pid) return s;  // ended before the signal: a failure
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  s.done_before = finished(out);
  kill(pid, sig);
  const auto t = Clock::now();
  int status = 0;
  waitpid(pid, &status, 0);
  s.stop_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  s.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return s;
}

// Every DIR/<stem>/ holds the four outputs and nothing else (no .tmp- directory, no stray file).
void expect_only_complete_outputs(const std::string& out) {
  for (const auto& d : fs::directory_iterator(out)) {
    std::vector<std::string> names;
    for (const auto& f : fs::directory_iterator(d.path())) names.push_back(f.path().filename());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"labels.npy", "labels.png", "map.pgm", "map.yaml"}))
        << d.path();
  }
}

TEST(CliInterrupt, SignalsStopCleanlyAndResumeEqualsAnUninterruptedRun) {
  // Three simulated scans, each under eight names: 24 scans, long enough a run to stop midway.
  const std::string base = test::temp_dir("cli_interrupt"), in = base + "/in";
  fs::create_directories(in);
  for (int seed = 1; seed <= 3; ++seed) {
    const std::string sim = base + "/sim" + std::to_string(seed);
    auto r = test::run_vkterrain("simulate scan --grid-size 60 --seed " + std::to_string(seed) +
                                 " --out " + sim);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int k = 0; k < 8; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "/s%02d.bin", (k * 3 + seed));
      fs::copy_file(sim + "/scan.bin", in + name);
    }
  }
  const std::string out = base + "/out", whole = base + "/whole";
  auto classify = [&](const std::string& backend, bool resume, const std::string& dir) {
    std::vector<std::string> a = {"classify", in,       "--grid-size", "60", "--backend",
                                  backend,    "--json", "--out",       dir};
    if (resume) a.push_back("--resume");
    return a;
  };

  // SIGINT after two scans: 130, the line saying what was done, only complete outputs.
  Stopped first = run_and_stop(classify("cpu", false, out), out, 2, SIGINT, base + "/first");
  ASSERT_EQ(first.exit_code, 130) << read_text(base + "/first.err");
  const size_t after_first = finished(out);
  ASSERT_LT(after_first, 24u) << "the run ended before the signal stopped it";
  std::printf("SIGINT: stopped %.0f ms after the signal, %zu of 24 scans done\n", first.stop_ms,
              after_first);
  // A hang guard, not a speed figure (perf/results/soak.md records the stop times measured).
  EXPECT_LT(first.stop_ms, 5000.0);
  const std::string err = read_text(base + "/first.err");
  EXPECT_NE(err.find("interrupted by SIGINT: " + std::to_string(after_first) + " of 24 scans"),
            std::string::npos)
      << err;
  auto j = nlohmann::json::parse(read_text(base + "/first.out"));
  EXPECT_EQ(j["interrupted"], "SIGINT");
  EXPECT_EQ(j["classified"], after_first);
  EXPECT_EQ(j["not_done"], 24 - after_first);
  expect_only_complete_outputs(out);

  // --resume on the Vulkan path, stopped by SIGTERM after one more scan: 143.
  Stopped second = run_and_stop(classify("vulkan", true, out), out, 1, SIGTERM, base + "/second");
  ASSERT_EQ(second.exit_code, 143) << read_text(base + "/second.err");
  const size_t after_second = finished(out);
  ASSERT_LT(after_second, 24u) << "the run ended before the signal stopped it";
  std::printf("SIGTERM: stopped %.0f ms after the signal, %zu of 24 scans done\n", second.stop_ms,
              after_second);
  EXPECT_LT(second.stop_ms, 5000.0);
  j = nlohmann::json::parse(read_text(base + "/second.out"));
  EXPECT_EQ(j["interrupted"], "SIGTERM");
  EXPECT_EQ(j["skipped"], after_first);
  expect_only_complete_outputs(out);

  // --resume to the end: the rest classified, the done ones skipped.
  auto r = test::run_vkterrain("classify " + in + " --grid-size 60 --backend cpu --json --resume" +
                               " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["skipped"], after_second);
  EXPECT_EQ(j["classified"], 24 - after_second);
  EXPECT_TRUE(j["interrupted"].is_null());

  // Byte for byte the uninterrupted run's.
  r = test::run_vkterrain("classify " + in + " --grid-size 60 --backend cpu --out " + whole);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  size_t files = 0;
  for (const auto& f : fs::recursive_directory_iterator(whole)) {
    if (!f.is_regular_file()) continue;
    const fs::path rel = fs::relative(f.path(), whole);
    EXPECT_EQ(read_text(fs::path(out) / rel), read_text(f.path())) << rel;
    ++files;
  }
  EXPECT_EQ(files, 24u * 4);
  expect_only_complete_outputs(out);
}

// --resume with one scan file: a bad command line (exit 2, one line), before any output.
TEST(CliInterrupt, ResumeNeedsManyScans) {
  const std::string base = test::temp_dir("cli_interrupt_bad");
  auto sim = test::run_vkterrain("simulate scan --grid-size 40 --out " + base + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto r = test::run_vkterrain("classify " + base + "/sim/scan.bin --resume --out " + base + "/o");
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(test::lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(base + "/o"));
}

}  // namespace
}  // namespace vkt
