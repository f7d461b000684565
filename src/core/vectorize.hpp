// Marks a loop whose iterations are independent (the fibers of a block's lanes), so that the
// compiler vectorises it without proving that the arrays do not overlap.
#pragma once

#if defined(__clang__)
#define ANEMONE_INDEPENDENT_ITERATIONS _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define ANEMONE_INDEPENDENT_ITERATIONS _Pragma("GCC ivdep") _Pragma("GCC unroll 1")
#else
#define ANEMONE_INDEPENDENT_ITERATIONS
#endif
