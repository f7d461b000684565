// The pass built for AVX2 (x86-64-v3), for processors that have it
// (core/instruction_set.hpp). Empty where the compiler's flags give that set already.
#include "block_pass.hpp"

#if ANEMONE_BUILD_AVX2_KERNELS
namespace anemone::detail {
namespace {
ANEMONE_PASS_BUILD(Avx2Build, ANEMONE_KERNEL_AVX2)
}  // namespace

template <class Real>
PassFunction<Real> avx2PassFor(DragModel drag, SolverMode mode, bool breaking) {
    return passOf<Avx2Build, Real>(drag, mode, breaking);
}
template PassFunction<double> avx2PassFor<double>(DragModel, SolverMode, bool);
template PassFunction<float> avx2PassFor<float>(DragModel, SolverMode, bool);

}  // namespace anemone::detail
#endif
