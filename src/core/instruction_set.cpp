#include "instruction_set.hpp"

#include <algorithm>

namespace anemone::detail {

InstructionSet bestSupportedInstructionSet() {
#if ANEMONE_DISPATCH_X86
    // __builtin_cpu_supports also checks that the operating system saves the wide registers.
    // The feature lists are x86-64-v4 and -v3, spelled out for clang 14, which has no levels.
    static const InstructionSet best = [] {
        __builtin_cpu_init();
        if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
            __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
            __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx2") &&
            __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2")) {
            return InstructionSet::Avx512;
        }
        if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
            __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2")) {
            return InstructionSet::Avx2;
        }
        return InstructionSet::Baseline;
    }();
    return std::max(best, kCompiledFor);
#else
    return kCompiledFor;
#endif
}

InstructionSet resolveInstructionSet(InstructionSet requested) {
    const InstructionSet best = bestSupportedInstructionSet();
    if (requested == InstructionSet::Best || requested > best) return best;
    return std::max(requested, kCompiledFor);
}

}  // namespace anemone::detail
