// Fibers: articulated skeletons (paper section 3 and 4). A fiber is a chain of nodes N_0 (the root,
// fixed) ... N_top with a radius per node; its segment lengths never change.
#pragma once

#include <anemone/track.hpp>

#include <cstdint>

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace anemone {

using FiberId = std::uint32_t;

/// How a fiber looks: read by the skin and the renderers, never by the solver.
struct FiberLook {
    enum class Skin {
        Tube,    ///< a generalised cylinder, the tip closed by a dome (tentacles)
        Column,  ///< a generalised cylinder closed at the top by a flat disc (an anemone's foot)
        Ribbon,  ///< a flat strip as wide as twice the radius (seagrass blades)
    };
    Skin skin = Skin::Tube;
    Colour baseColour{0.6f, 0.1f, 0.1f}, tipColour{0.9f, 0.4f, 0.4f};
    int stripes = 0;  ///< bands along the fiber, 0 = a plain gradient from base to tip
    Colour stripeColour{1.0f, 1.0f, 1.0f};
    Colour discColour{0.5f, 0.1f, 0.1f};  ///< Column: the top disc
    /// A pattern over the skin in `patternColour`, drawn by the renderer's shader from the
    /// skin's UVs (exports keep the gradient and stripes only): round spots, a blotchy mottle, or
    /// stripes along the fiber, `patternCells` of them around it (spots and mottle: as many
    /// cells around, and as many along as keep them round).
    enum class Pattern { None, Spots, Mottle, Stripes };
    Pattern pattern = Pattern::None;
    int patternCells = 0;
    Colour patternColour{1.0f, 1.0f, 1.0f};
    /// In [0, 1): the animal's own layout of the pattern and a small shift of its brightness,
    /// so that two animals of a species differ.
    float variation = 0.0f;
    /// In [0, 1]: how much light the thin outer part of a tentacle lets through from behind,
    /// towards its tip (0: opaque).
    float tipTranslucency = 0.0f;
    /// Column: the mouth drawn at the centre of the top (oral) disc, its radius over the disc's
    /// (0: none), with the disc's radial lines and a paler collar (capitulum) below its rim.
    float mouth = 0.0f;
    /// What the fiber is part of, for tools that edit fibers by kind (the viewer's species
    /// panel): e.g. "actinia-fragacea tentacle", "seagrass blade"; empty = a plain fiber.
    std::string group;
};

/// The description of one fiber, in its rest shape. Node 0 is the root.
struct FiberDesc {
    /// Rest positions of the nodes, m, root first, at least 2. Consecutive nodes must differ: the
    /// distances are the segment lengths L_i. A curved rest shape is allowed
    /// (docs/paper-map.md#curved-rest-shapes).
    std::vector<Vec3> restNodes;
    /// Radius r_i at each node, m, > 0 (one per node).
    std::vector<double> radii;
    /// Material stiffness K in k_i = r_i^n K (eq. 11). Unit N/m^(n+1), so that k_i L_i is a force.
    double stiffness = 1.0;
    /// Exponent n of eq. 11: larger n bends more locally (figure 10).
    double exponent = 2.0;
    /// Young's modulus E of the material, Pa: the beam bending law's stiffness (joint i resists
    /// with E I / l, I the section's second moment). The paper's law ignores it. The default is a
    /// soft rubber's; docs/species.md gives measured values for tissues and plants.
    double youngModulus = 1e6;
    /// Thickness of a flat section, m; 0 = a round one. The beam law then takes the section as a
    /// 2 r wide, `thickness` thick strip (a seagrass or kelp blade, bending across its flat
    /// side): I = 2 r t^3 / 12 and area 2 r t, instead of pi r^4 / 4 and pi r^2.
    double thickness = 0.0;
    /// Density of the fiber's material, kg/m^3; 0 = the fluid's (neutrally buoyant). Gravity and
    /// buoyancy act on the difference; the dynamic mode also uses it for the nodes' mass.
    double density = 0.0;
    /// Breaking threshold on the force carried to a node, N (paper section 4.3): when the net
    /// force at node i exceeds it, nodes i..top detach and drift with the flow. A fiber breaks
    /// once; the stump stays. Infinity = never.
    double breakingForce = std::numeric_limits<double>::infinity();
    /// Anchors the root on a node of another fiber, as a tentacle on the top of its anemone's
    /// foot (docs/paper-map.md#anchoring): the root then rides on that node and turns with its
    /// frame, keeping its rest offset from it. -1: the root is fixed in the world. The anchor must
    /// be added first.
    int anchorFiber = -1;
    /// The node of `anchorFiber` the root rides on; -1 = its top node.
    int anchorNode = -1;
    /// Interpolated instead of simulated (the paper's figure 18): the fiber bends as the blend of
    /// these guide fibers' bends, weighted by `guideWeights` (normalised). Guides must be added
    /// first, have the same node count, and not be interpolated themselves. Empty: simulated.
    std::vector<FiberId> guides;
    std::vector<double> guideWeights;
    FiberLook look;
};

/// Radius profiles along a fiber of `nodeCount` nodes, root first.
/// Geometric: r_i = base * ratio^i (the paper's figure 12 uses base 4, ratio 0.94).
[[nodiscard]] std::vector<double> geometricRadii(int nodeCount, double base, double ratio);
/// Linear from base (root) to tip.
[[nodiscard]] std::vector<double> linearRadii(int nodeCount, double base, double tip);

/// A straight fiber from `root` along `direction` (normalised), `nodeCount` nodes spaced
/// `segmentLength`.
[[nodiscard]] std::vector<Vec3> straightNodes(Vec3 root, Vec3 direction, int nodeCount,
                                              double segmentLength);

/// The most nodes one fiber may have, and the largest stiffness exponent n (past 64, K / l^n
/// leaves a double's range for any length the scale allows). Every entry point (scene files,
/// the C++ API through validate(), Python, WebAssembly) holds fibers to these.
inline constexpr std::size_t kMaxNodesPerFiber = 100'000;
inline constexpr double kMaxExponent = 64.0;

/// Empty string when the description is usable, else what is wrong with it (for API users; the
/// scene loader gives file positions for the same rules).
[[nodiscard]] std::string validate(const FiberDesc& fiber);

}  // namespace anemone
