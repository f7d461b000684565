// The pass built for AVX-512 (x86-64-v4), for processors that have it
// (core/instruction_set.hpp). Empty where the compiler's flags give that set already.
#include "block_pass.hpp"

#if ANEMONE_BUILD_AVX512_KERNELS
namespace anemone::detail {
namespace {
ANEMONE_PASS_BUILD(Avx512Build, ANEMONE_KERNEL_AVX512)
}  // namespace

template <class Real>
PassFunction<Real> avx512PassFor(DragModel drag, SolverMode mode, bool breaking) {
    return passOf<Avx512Build, Real>(drag, mode, breaking);
}
template PassFunction<double> avx512PassFor<double>(DragModel, SolverMode, bool);
template PassFunction<float> avx512PassFor<float>(DragModel, SolverMode, bool);

}  // namespace anemone::detail
#endif
