// The contact response: keeps a fiber's attached nodes outside the terrain and the rocks (the
// paper's future work on rocks), run by the solver at the end of every pass over a block.
#pragma once

#include <anemone/obstacles.hpp>
#include <anemone/settings.hpp>

#include "../fiber/fiber_blocks.hpp"

namespace anemone::detail {

/// From the first node found inside an obstacle, the chain is rebuilt with each node that would
/// be inside pushed out along the obstacle's outward direction and its segment turned to reach
/// it, without changing a segment's length; the joint's state is set to the turned direction (an
/// inelastic contact: the dynamic mode's joint rate is cleared). Scalar, in double, and only for
/// the lanes that touch something.
template <SolverMode kMode, class Real>
void resolveContacts(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& model,
                     FiberStateT<Real>& state, const Obstacles& obstacles);

}  // namespace anemone::detail
