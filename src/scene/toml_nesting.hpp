// How deeply a TOML text nests, measured before the TOML library parses it. The library
// recurses once per level of every kind of nesting (dotted keys `a.b.c = 1`, table headers
// `[a.b.c]`, arrays, inline tables) when it builds and frees the document, and it limits only
// arrays and inline tables; 50,000 dotted levels in a 100 KB file overflow the stack. This
// scanner is a small state machine over the text (strings, comments, keys, values) with no
// recursion; it counts every kind of nesting together.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace anemone::detail {

struct NestingProblem {
    std::size_t line = 0, column = 0;  ///< 1-based, where the limit was passed
    std::size_t depth = 0;
};

/// The first place where `text` nests deeper than `maxDepth` levels, if any. Malformed text is
/// not this scanner's business (the parser reports it); it only has to never under-count.
[[nodiscard]] std::optional<NestingProblem> findExcessiveNesting(std::string_view text,
                                                                 std::size_t maxDepth);

}  // namespace anemone::detail
