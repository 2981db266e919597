// SIGTERM ends a run at the next step with its outputs finalized; --restart continues it. After SIGKILL,
// --restart continues from the killed run's PATH.tmp to the same end state as an unbroken run.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "../solver/results_read.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kBin = HFDEM_BIN_DIR;

std::string capture(const std::string& cmd, int* rc) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int st = p ? pclose(p) : -1;
  *rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

/// A 2 x 2 m pore-flow box with an impervious fracture, its [time] table `time`.
void write_scene(const fs::path& path, const std::string& time) {
  std::ofstream s(path);
    s << "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.05\n[physics]\npore_flow = true\n"
         "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\nflow = \"impervious\"\n"
         "[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n" << "[time]\n" << time;
}

/// Starts hfdem-solve MODEL -o RESULTS in the background (stderr to LOG).
pid_t start_solve(const fs::path& model, const fs::path& results, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) dup2(fileno(f), STDERR_FILENO);
    execl((kBin + "/hfdem-solve").c_str(), "hfdem-solve", model.c_str(), "-o", results.c_str(), "--no-progress",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}
}  // namespace

TEST(Signals, SigtermFinalizesResultsAndRestartContinues) {
  char tmpl[] = "/tmp/hfdem-signal-XXXXXX";
  const fs::path dir = mkdtemp(tmpl);
  write_scene(dir / "scene.toml", "end = 1000.0\noutput_interval = 0.01\nmax_outputs = 1e6\n");  // far more steps than the test waits for
  int rc = 0;
  capture(kBin + "/hfdem-mesh " + (dir / "scene.toml").string() + " -o " + (dir / "model.h5").string(), &rc);
  ASSERT_EQ(rc, 0);
  const fs::path results = dir / "results.h5";
  const fs::path log = dir / "solve.log";
  const pid_t pid = start_solve(dir / "model.h5", results, log);
  ASSERT_GE(pid, 0);
  // Wait until the run has written a few outputs to its temporary file, then stop it.
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(results.string() + ".tmp") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_TRUE(fs::exists(results));
  EXPECT_FALSE(fs::exists(results.string() + ".tmp"));

  // The stopped file is complete and readable.
  std::string info = capture(kBin + "/hfdem-post info " + results.string(), &rc);
  EXPECT_EQ(rc, 0) << info;
  EXPECT_NE(info.find("pore_pressure"), std::string::npos) << info;

  // The run said where it stopped: "hfdem-solve: interrupted (explicit): N steps ...".
  std::ifstream lf(log);
  const std::string text((std::istreambuf_iterator<char>(lf)), std::istreambuf_iterator<char>());
  const auto at = text.find("interrupted (explicit): ");
  ASSERT_NE(at, std::string::npos) << text;
  const long long stopped = std::atoll(text.c_str() + at + std::string("interrupted (explicit): ").size());
  ASSERT_GT(stopped, 0);

  // --restart continues it from there (200 more steps, then it stops again).
  const fs::path more = dir / "more.h5";
  info = capture(kBin + "/hfdem-solve --restart " + results.string() + " -o " + more.string() +
                     " --no-progress --max-steps " + std::to_string(stopped + 200), &rc);
  EXPECT_EQ(rc, 130) << info;
  EXPECT_NE(info.find("restarting " + results.string()), std::string::npos) << info;
  EXPECT_NE(info.find("(step " + std::to_string(stopped) + ")"), std::string::npos) << info;
  EXPECT_NE(info.find("interrupted (explicit): " + std::to_string(stopped + 200) + " steps"), std::string::npos) << info;
  EXPECT_TRUE(fs::exists(more));
  fs::remove_all(dir);
}

TEST(Signals, SigkillLeavesATmpThatRestartContinuesToTheUnbrokenEndState) {
  char tmpl[] = "/tmp/hfdem-sigkill-XXXXXX";
  const fs::path dir = mkdtemp(tmpl);
  write_scene(dir / "scene.toml", "end = 1.5\noutput_interval = 0.01\n");  // a few seconds of work
  int rc = 0;
  capture(kBin + "/hfdem-mesh " + (dir / "scene.toml").string() + " -o " + (dir / "model.h5").string(), &rc);
  ASSERT_EQ(rc, 0);
  const fs::path whole = dir / "whole.h5", killed = dir / "killed.h5", tmp = dir / "killed.h5.tmp";
  capture(kBin + "/hfdem-solve " + (dir / "model.h5").string() + " -o " + whole.string() + " --no-progress", &rc);
  ASSERT_EQ(rc, 0);

  const pid_t pid = start_solve(dir / "model.h5", killed, dir / "solve.log");
  ASSERT_GE(pid, 0);
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(tmp) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_FALSE(fs::exists(killed)) << "the run finished before it was killed: lengthen time.end";
  ASSERT_TRUE(fs::exists(tmp));

  // The .tmp holds every output flushed before the kill; --restart continues from the last of them.
  const std::string info = capture(kBin + "/hfdem-solve --restart " + tmp.string() + " --no-progress", &rc);
  ASSERT_EQ(rc, 0) << info;
  EXPECT_NE(info.find("restarting " + tmp.string()), std::string::npos) << info;
  EXPECT_TRUE(fs::exists(killed));
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_EQ(hfdem::test::output_count(killed.string()), hfdem::test::output_count(whole.string()));
  const std::vector<double> a = hfdem::test::output_field(whole.string(), -1, "pore_pressure");
  const std::vector<double> b = hfdem::test::output_field(killed.string(), -1, "pore_pressure");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "pore node " << k;  // bitwise
  fs::remove_all(dir);
}
