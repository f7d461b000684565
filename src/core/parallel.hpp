// The one parallel loop of the library. Work items must be independent: results never depend on
// how they are split, so they do not depend on the thread count either.
//
// oneTBB runs it on native builds. The WebAssembly build has no threads (a page that used them
// would need cross-origin isolation headers from its server), so there it is a plain loop:
// ANEMONE_SERIAL, set by web/CMakeLists.txt.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>

#if !ANEMONE_SERIAL
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace anemone::detail {

/// The threads a world or a skin builder runs its loops on: `requested` of them, or every core
/// when it is 0 or less.
class WorkerThreads {
public:
    explicit WorkerThreads(int requested) {
#if !ANEMONE_SERIAL
        const int threads = requested > 0 ? requested : tbb::this_task_arena::max_concurrency();
        arena_ = std::make_unique<tbb::task_arena>(std::max(threads, 1));
#else
        (void)requested;
#endif
    }

    /// Runs body(i) for i in [0, count).
    template <class Body>
    void parallelFor(std::size_t count, const Body& body) {
#if !ANEMONE_SERIAL
        arena_->execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1),
                              [&](const tbb::blocked_range<std::size_t>& range) {
                                  for (std::size_t i = range.begin(); i != range.end(); ++i)
                                      body(i);
                              });
        });
#else
        for (std::size_t i = 0; i < count; ++i) body(i);
#endif
    }

private:
#if !ANEMONE_SERIAL
    std::unique_ptr<tbb::task_arena> arena_;
#endif
};

}  // namespace anemone::detail
