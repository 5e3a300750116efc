#pragma once
// `vtolverify tune`'s outputs rendered from its run (studies/tune.hpp): tuned.toml, tune.md,
// tune.json and the admissible-region figures.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/model/settings.hpp"  // scenario_toml
#include "vtolverify/output/figures.hpp"
#include "vtolverify/studies/tune.hpp"

namespace vtol {

nlohmann::json to_json(const TuneRun& run);
std::string tune_markdown(const TuneRun& run);
/// The admissible region of each channel in the (k1, log10 k2) plane at the chosen lambda,
/// coloured by the ZOH margin 1 - rho.
std::vector<Figure> admissible_figures(const TuneRun& run);
/// Writes tuned.toml, tune.md, tune.json and the figures into `dir` (figures in dir/figures).
std::vector<FigureResult> write_tune(const TuneRun& run, const std::filesystem::path& dir);

}  // namespace vtol
