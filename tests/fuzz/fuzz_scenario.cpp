// Fuzz target: a scenario file, read and validated as `--config FILE` is. Every input must
// either load or be refused with a ScenarioError; any other exception, a crash, a hang or a
// sanitizer report is a bug. A scenario that passes validation must give a finite sample
// count and a configuration JSON without NaN (JSON has no NaN: nlohmann writes null).
#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "fuzz_common.hpp"
#include "vtolverify/model/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vtol::fuzz::input_file("scenario.toml", data, size);
  vtol::KeyOrigins origins;
  try {
    const vtol::Scenario s = vtol::load_scenario(path.string(), vtol::Scenario{}, origins);
    vtol::validate(s, origins);
    if (s.sample_count() < 1) std::abort();  // validation promised T > t_s > 0
    const std::string j = vtol::to_json(s).dump();
    if (j.find("null") != std::string::npos) std::abort();  // a non-finite number got through
  } catch (const vtol::ScenarioError&) {
    // refused with a message: the expected outcome for bad input
  }
  return 0;
}
