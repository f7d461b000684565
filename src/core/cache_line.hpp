// Storage that starts on a cache line, for the solver's structure-of-arrays state.
//
// A block's row of one array (its kLanes fibers at one node) is 64 bytes: one cache line when the
// array starts on a line, two otherwise (std::vector's memory is 16-byte aligned), so that every
// other 256-bit load of the pass would straddle two lines and two threads stepping neighbouring
// blocks would write to the same line. Measured in docs/performance.md ("What was done").
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace anemone::detail {

inline constexpr std::size_t kCacheLine = 64;

/// std::allocator, but every allocation starts on a cache line.
template <class T>
struct CacheLineAllocator {
    using value_type = T;
    CacheLineAllocator() = default;
    template <class U>
    constexpr CacheLineAllocator(const CacheLineAllocator<U>& /*other*/) noexcept {}
    [[nodiscard]] T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{kCacheLine}));
    }
    void deallocate(T* p, std::size_t /*n*/) noexcept {
        ::operator delete (p, std::align_val_t{kCacheLine});
    }
    template <class U>
    bool operator==(const CacheLineAllocator<U>& /*other*/) const noexcept {
        return true;
    }
};

/// The solver's per-node and per-lane arrays.
template <class T>
using LaneArray = std::vector<T, CacheLineAllocator<T>>;

}  // namespace anemone::detail
