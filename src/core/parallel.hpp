// The one parallel loop of the library. Work items must be independent: results never depend on
// how they are split, so they do not depend on the thread count either.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstddef>

namespace anemone::detail {

/// Runs body(i) for i in [0, count) on the arena's threads.
template <class Body>
void parallelFor(tbb::task_arena& arena, std::size_t count, const Body& body) {
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1),
                          [&](const tbb::blocked_range<std::size_t>& range) {
                              for (std::size_t i = range.begin(); i != range.end(); ++i) body(i);
                          });
    });
}

}  // namespace anemone::detail
