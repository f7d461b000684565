#pragma once

#include <anemone/scene.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace anemone::detail {

/// Levenshtein distance.
[[nodiscard]] std::size_t editDistance(std::string_view a, std::string_view b);
/// The candidate closest to `word` if it is close enough to be a likely typo, else "".
[[nodiscard]] std::string closestName(std::string_view word,
                                      const std::vector<std::string>& candidates);

}  // namespace anemone::detail
