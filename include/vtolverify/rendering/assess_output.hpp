#pragma once
// `vtolverify assess`'s outputs rendered from its assessment (studies/assess.hpp): the one
// page as Markdown and HTML, assessment.json, the figures, and the repair's and the
// certificates' own files.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/output/document.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/studies/assess.hpp"

namespace vtol {

nlohmann::json to_json(const Assessment& a);
/// The one page: the scenario, a verdict line per channel, then the evidence; the drawn
/// figures are embedded from figure_dir/NAME.png.
Document assessment_document(const Assessment& a, const std::vector<FigureResult>& figures,
                             const std::filesystem::path& figure_dir);
/// Per channel, S_c of both flights against time with the band shaded (figures/S_<channel>).
std::vector<Figure> assessment_figures(const Assessment& a);
/// Writes assessment.md, assessment.html, assessment.json into `dir`; tuned.toml when a repair
/// was found; with the certificates, certify's own certify.md, certify.json and a
/// witness_<channel>.csv per falsified channel (`replay_prefix` as in write_certify); and with
/// `figures` the figures into dir/figures first.
std::vector<FigureResult> write_assessment(const Assessment& a, const std::filesystem::path& dir, bool figures,
                                           const std::string& replay_prefix);

}  // namespace vtol
