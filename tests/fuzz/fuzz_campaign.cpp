// Fuzz target: a campaign file, read and validated as `campaign --config FILE` is (every
// cell's scenario included). Every input must load or be refused with a ScenarioError
// (CampaignError is one); anything else is a bug.
#include <cstdlib>

#include "fuzz_common.hpp"
#include "vtolverify/campaign/campaign.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vtol::fuzz::input_file("campaign.toml", data, size);
  try {
    const vtol::Campaign c = vtol::load_campaign(path.string());
    if (c.run_count() < 1) std::abort();
    (void)vtol::run_scenario(c, c.run_count() - 1);  // the last run's scenario resolves too
  } catch (const vtol::ScenarioError&) {
  }
  return 0;
}
