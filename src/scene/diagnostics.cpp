// Diagnostic formatting and "did you mean" suggestions.
#include "diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace anemone {

std::string Diagnostic::format() const {
    const char* level = severity == Severity::Error ? "error" : "warning";
    std::string where = line > 0 ? fmt::format("{}:{}:{}", file, line, column) : file;
    if (keyPath.empty()) return fmt::format("{}: {}: {}", where, level, message);
    return fmt::format("{}: {}: {}: {}", where, level, keyPath, message);
}

bool SceneLoadResult::hasErrors() const {
    return std::any_of(diagnostics.begin(), diagnostics.end(), [](const Diagnostic& d) {
        return d.severity == Diagnostic::Severity::Error;
    });
}

bool SceneLoadResult::hasUnknownKeys() const {
    return std::any_of(diagnostics.begin(), diagnostics.end(),
                       [](const Diagnostic& d) { return d.unknownKey; });
}

namespace detail {

std::size_t editDistance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::string closestName(std::string_view word, const std::vector<std::string>& candidates) {
    // Bounded work, whatever the file holds: no suggestion for a name longer than any real key
    // or name, and only the first candidates are compared (a typo's target is among the first of
    // a table's keys, or of a scene's carriers, in every real scene).
    constexpr std::size_t kLongestName = 64, kMostCandidates = 256;
    std::string best;
    if (word.size() > kLongestName) return best;
    std::size_t bestDistance = std::max<std::size_t>(2, word.size() / 3) + 1;
    const std::size_t compared = std::min(candidates.size(), kMostCandidates);
    for (std::size_t k = 0; k < compared; ++k) {
        const std::string& c = candidates[k];
        const std::size_t lengthGap =
            c.size() > word.size() ? c.size() - word.size() : word.size() - c.size();
        if (lengthGap >= bestDistance) continue;  // the distance is at least the length gap
        const std::size_t d = editDistance(word, c);
        if (d < bestDistance) {
            bestDistance = d;
            best = c;
        }
    }
    return best;
}

}  // namespace detail
}  // namespace anemone
