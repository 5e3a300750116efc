#pragma once
// `vtolverify certify`'s outputs rendered from its run (studies/certify.hpp): certify.json,
// certify.md and the witnesses' disturbance tables.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "vtolverify/studies/certify.hpp"

namespace vtol {

nlohmann::json to_json(const CertifyRun& run);

/// certify.md: the sandwich table, the assumptions, the falsifier's protocol and the replay.
std::string certify_markdown(const CertifyRun& run, const std::string& replay_prefix);
/// Writes certify.json, certify.md, witness_<channel>.csv (one per falsified channel) and
/// witness_horizon.csv (the horizon falsifier's, every channel) into `dir`. `replay_prefix` is the `vtolverify simulate ...` command that reproduces the
/// scenario; the witness file and its flight time are appended per channel.
void write_certify(const CertifyRun& run, const std::filesystem::path& dir, const std::string& replay_prefix);

}  // namespace vtol
