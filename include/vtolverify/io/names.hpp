#pragma once
// The nearest known name to a mistyped one, for "did you mean" in the command line's and the
// scenario reader's messages.
#include <cstddef>
#include <string>
#include <vector>

namespace vtol {

/// Edit distance of a and b: insertions, deletions, substitutions and transpositions of
/// neighbours each count 1 (optimal string alignment), so "simulte" is 1 from "simulate".
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The known name closest to `word`, "" when none is within a third of its length (at
/// least 1, at most 3 edits): a guess further off would mislead more than help.
std::string closest_name(const std::string& word, const std::vector<std::string>& known);

}  // namespace vtol
