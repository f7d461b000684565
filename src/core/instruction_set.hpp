// Runtime dispatch of the hot kernels by instruction set (docs/performance.md#runtime-dispatch).
//
// A kernel that matters for speed (the solver's pass, with the field's lane kernel inside it) is
// written once, as a template, and built several times in the same translation unit: a wrapper
// per instruction set carries that set as a target attribute and `flatten`, so the whole kernel is
// inlined into it and compiled for that set. Nothing else in the program is built for more than
// the compiler's flags allow, so no inline function shared with other code (a std::vector
// member, a glm function) can carry instructions that the processor lacks: that is the trap of
// building whole files with different -march flags and linking them together.
#pragma once

#include <anemone/settings.hpp>

namespace anemone::detail {

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(__EMSCRIPTEN__)
#define ANEMONE_DISPATCH_X86 1
#else
#define ANEMONE_DISPATCH_X86 0
#endif

/// The set every function of this build already uses: what the compiler's flags give.
constexpr InstructionSet kCompiledFor =
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__) && defined(__AVX512DQ__)
    InstructionSet::Avx512;
#elif defined(__AVX2__) && defined(__FMA__)
    InstructionSet::Avx2;
#else
    InstructionSet::Baseline;
#endif

// A wrapper built for AVX2 or AVX-512 exists only where the compiler's flags do not give that
// set already (there the plain build is that set).
#if ANEMONE_DISPATCH_X86 && !(defined(__AVX2__) && defined(__FMA__))
#define ANEMONE_BUILD_AVX2_KERNELS 1
#else
#define ANEMONE_BUILD_AVX2_KERNELS 0
#endif
#if ANEMONE_DISPATCH_X86 && !defined(__AVX512F__)
#define ANEMONE_BUILD_AVX512_KERNELS 1
#else
#define ANEMONE_BUILD_AVX512_KERNELS 0
#endif

// The wrappers' attributes. The lane layout puts a block's row in exactly one 64-byte register,
// so the AVX-512 build asks GCC for 512-bit vectors (its generic tuning would split them in two).
#define ANEMONE_KERNEL_BASELINE
#define ANEMONE_KERNEL_AVX2 __attribute__((target("arch=x86-64-v3"), flatten))
#if defined(__clang__)
#define ANEMONE_KERNEL_AVX512 __attribute__((target("arch=x86-64-v4"), flatten))
#else
#define ANEMONE_KERNEL_AVX512 \
    __attribute__((target("arch=x86-64-v4,prefer-vector-width=512"), flatten))
#endif

/// The best set this processor and its operating system run.
[[nodiscard]] InstructionSet bestSupportedInstructionSet();

/// What a requested set resolves to here: Best and any set the processor cannot run give the
/// best it runs; a set at or below kCompiledFor gives kCompiledFor (the plain build is that).
[[nodiscard]] InstructionSet resolveInstructionSet(InstructionSet requested);

}  // namespace anemone::detail
