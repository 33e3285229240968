#include "core/child_process.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <stdexcept>

#include "tests/support/test_support.h"

namespace gtrs::core {
namespace {

class ChildProcess : public testing::TempDirTest {};

TEST_F(ChildProcess, HandsBackTheTextTheWorkReturns) {
  int touched = 0;
  const ChildResult r = RunChild(Temp("r.txt"), [&] {
    touched = 1;  // the child's copy: the parent's stays 0
    return std::string("hello\nworld");
  });
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.text, "hello\nworld");
  EXPECT_EQ(touched, 0);
}

TEST_F(ChildProcess, SaysWhyAChildFailed) {
  ChildResult r =
      RunChild(Temp("a.txt"), []() -> std::string { throw std::runtime_error("no map here"); });
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "no map here");
  r = RunChild(Temp("b.txt"), []() -> std::string {
    std::raise(SIGKILL);
    return "";
  });
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "killed by signal " + std::to_string(SIGKILL));
  r = RunChild(Temp("c.txt"), []() -> std::string { _exit(7); });
  EXPECT_EQ(r.error, "exited with status 7");
}

TEST_F(ChildProcess, AChildPastItsDeadlineIsKilled) {
  const auto start = std::chrono::steady_clock::now();
  const ChildResult r = RunChild(
      Temp("slow.txt"),
      []() -> std::string {
        while (true) ::pause();
      },
      0.2);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.error, "timed out after 0.2 s");
  EXPECT_LT(took, 5.0);
  // One that finishes in time is not touched.
  const ChildResult quick = RunChild(
      Temp("quick.txt"), [] { return std::string("done"); }, 5.0);
  EXPECT_TRUE(quick.ok) << quick.error;
  EXPECT_FALSE(quick.timed_out);
  EXPECT_EQ(quick.text, "done");
}

}  // namespace
}  // namespace gtrs::core
