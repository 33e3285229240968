#pragma once

// Shared test helpers: a per-test temporary folder and the check that an
// input error names the right place.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

#include "core/error.h"

namespace gtrs::testing {

// A file's whole contents (empty when it cannot be read).
inline std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Standard output and error of a shell command, and its exit status.
inline std::pair<int, std::string> Shell(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// A fresh folder per test, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (std::string(info->test_suite_name()) + "_" + std::to_string(::getpid()) + "_" +
            info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::permissions(dir_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(dir_, ec);
  }
  std::string Temp(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;
};

// Runs fn, which must throw core::InputError at `where`; checks that the
// message reads "where: problem" and that the problem holds every fragment.
inline void ExpectInputError(const std::function<void()>& fn, const std::string& where,
                             const std::vector<std::string>& fragments) {
  try {
    fn();
    ADD_FAILURE() << "no InputError, expected one at " << where;
  } catch (const core::InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.where(), where) << message;
    EXPECT_EQ(message.rfind(where + ": ", 0), 0u) << message;
    for (const std::string& fragment : fragments) {
      EXPECT_NE(e.problem().find(fragment), std::string::npos)
          << "'" << fragment << "' not in: " << message;
    }
  }
}

}  // namespace gtrs::testing
