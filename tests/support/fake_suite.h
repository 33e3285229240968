#pragma once

// A suite (four scenarios unless asked) on fake worlds, for tests of whole runs: scenario
// s3's simulator fails (a harness failure), the others have a lead car at
// a distance set by the seed.

#include <memory>
#include <string>

#include "scenarios/scenario.h"
#include "sim/evaluation.h"
#include "tests/support/fake_world.h"

namespace gtrs::testing {

inline scenarios::Suite FakeSuite(int scenarios = 4) {
  scenarios::Suite suite;
  suite.name = "fake";
  suite.hash = "0123";
  for (int i = 0; i < scenarios; ++i) {
    scenarios::Scenario s;
    s.name = "s" + std::to_string(i);
    s.seed = 100 + i;
    s.t0_s = 10.0;
    s.followups = 2;
    s.tags = {i % 2 == 0 ? "even" : "odd", "fake"};
    suite.scenarios.push_back(s);
  }
  return suite;
}

inline sim::WorldFactory FakeSuiteFactory() {
  return [](const scenarios::Scenario& s) -> std::unique_ptr<sim::World> {
    if (s.name == "s3") throw sim::SimulatorError("SUMO failed on s3");
    FakeWorld::State st;
    st.time = s.t0_s;
    st.cars = {{"lead", 50.0 + 10.0 * static_cast<double>(s.seed % 7), 0.0, 5.0}};
    return std::make_unique<FakeWorld>(st);
  };
}

}  // namespace gtrs::testing
