// The light gtrs-bench: it lists every command, runs the light ones without
// loading the simulator, the renderer or libtorch, and hands the others to
// gtrs-bench-full with the same arguments.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include "bench/command_list.h"
#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

using testing::Shell;

// The subcommand names of a help text ("Subcommands:" and two-space indents).
std::set<std::string> Listed(const std::string& help) {
  std::set<std::string> names;
  std::istringstream in(help.substr(help.find("Subcommands:")));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line) && line.rfind("  ", 0) == 0) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    names.insert(name);
  }
  return names;
}

TEST(LightCli, BothExecutablesListEveryCommand) {
  std::set<std::string> all;
  for (const CommandInfo& c : kCommands) all.insert(c.name);
  const auto [light_status, light] = Shell(std::string(GTRS_BENCH_BINARY) + " --help");
  const auto [full_status, full] = Shell(std::string(GTRS_BENCH_FULL_BINARY) + " --help");
  EXPECT_EQ(light_status, 0);
  EXPECT_EQ(full_status, 0);
  EXPECT_EQ(Listed(light), all);
  EXPECT_EQ(Listed(full), all);
}

TEST(LightCli, LinksNoHeavyBackend) {
  const auto [status, libs] = Shell("ldd " + std::string(GTRS_BENCH_BINARY));
  ASSERT_EQ(status, 0) << libs;
  for (const char* heavy : {"torch", "sumo", "OSMesa", "opencv", "gdal", "gdcm"})
    EXPECT_EQ(libs.find(heavy), std::string::npos) << heavy << " in\n" << libs;
  // The full one has them.
  EXPECT_NE(Shell("ldd " + std::string(GTRS_BENCH_FULL_BINARY)).second.find("torch"),
            std::string::npos);
}

TEST(LightCli, HandsTheOtherCommandsOverWithTheirArguments) {
  // A heavy command's own help and its own refusals come back unchanged.
  const auto [status, help] = Shell(std::string(GTRS_BENCH_BINARY) + " run --help");
  EXPECT_EQ(status, 0);
  EXPECT_NE(help.find("--planner"), std::string::npos) << help;
  const auto [bad, message] =
      Shell(std::string(GTRS_BENCH_BINARY) + " sweep --suite /nonexistent.json --rotation 5");
  EXPECT_EQ(bad, 2) << message;
  EXPECT_NE(message.find("/nonexistent.json"), std::string::npos) << message;
  // compare --html draws replayed scenes: the full one takes it (and says
  // what is wrong with the runs named here).
  const auto [html, text] = Shell(std::string(GTRS_BENCH_BINARY) +
                                  " compare /nonexistent_a /nonexistent_b --html /tmp/x");
  EXPECT_EQ(html, 2) << text;
}

}  // namespace
}  // namespace gtrs::bench
