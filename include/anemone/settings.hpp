// The world's settings: every option of the fluid and the solver, with its default and its valid
// range stated once, and one table of them (forEachSetting) that gives each its scene-file key
// and its line of doc. The scene loader and writer, Python's keywords and settings dict, the
// viewer's sliders, the CLI and the solver all read the ranges from here, and the enums' names
// from their nameOf (anemone/enum_names.hpp).
#pragma once

#include <anemone/enum_names.hpp>
#include <anemone/track.hpp>

#include <limits>
#include <numbers>
#include <string>
#include <string_view>

namespace anemone {

enum class DragModel {
    Linear,     ///< eq. 9, the paper's choice: F = A V, A = 1/2 rho L r
    Quadratic,  ///< eq. 6-8: F = 1/2 rho |V|^2 L 2r C_D(Re) V/|V|, Re = rho |V| 2r / mu
};

/// Which part of the flow a fiber's drag acts on (docs/validation.md#drag-direction).
enum class DragDirection {
    /// The paper's law under the paper's bending, the normal one under the beam law (the
    /// calibrated law, for which the along-the-flow drag is 8 to 31 % of the length off in the
    /// cases of docs/validation.md#drag-direction).
    Auto,
    /// The whole relative flow, as the paper (eq. 6-9): a blade lying along the flow is pushed
    /// as hard as one across it.
    Flow,
    /// Pressure drag (the drag law) on the flow's component across each segment, and skin
    /// friction (`skinFriction`) along it: a slender body in a current, as in the flume studies.
    Normal,
};

enum class SolverMode {
    /// The paper's quasi-static algorithm (section 4), with relaxation
    /// (docs/paper-map.md#relaxation).
    Paper,
    /// Inertia, implicit spring-dampers and drag damping: sways, overshoots and settles, and has
    /// the same equilibrium as Paper (docs/dynamic-mode.md).
    Dynamic,
};

/// How a joint's bend follows from the loads on the fiber (docs/validation.md).
enum class BendingLaw {
    /// The paper's eq. 10-12: a joint bends by the force across its segment plus the force the
    /// joint above transmits, with the stiffness k_i = r_i^n K of eq. 11. Visually tuned; K has
    /// no unit a measured material gives.
    Paper,
    /// An Euler-Bernoulli beam, discretised: a joint turns by the true bending moment of every
    /// load above it (lever arms included) over the section's EI, with E each fiber's Young's
    /// modulus. Calibrated against the classical cantilever solutions.
    Beam,
};

/// Whether the water knows the sea floor and the rocks (docs/flow.md).
enum class SeabedFlow {
    /// No flow into the terrain or the rocks: the local singularities' images in the floor, the
    /// sphere theorem's doublet round each rock, and a thin wall layer that takes the rest of the
    /// normal flow away at the surfaces.
    Solid,
    /// The paper's field: the water flows through the floor and the rocks.
    Open,
};
/// The bottom boundary layer over the terrain (docs/flow.md#boundary-layer).
enum class BoundaryLayer {
    /// The log law u(z) = (u* / kappa) ln(1 + z / z0) from the floor up, blended smoothly to the
    /// free stream at the layer's height.
    Log,
    None,  ///< the water is as fast at the sand as above it
};
/// Whether the fibers standing on the terrain slow the water among them (docs/flow.md#canopies).
enum class CanopyShelter {
    /// The current inside a canopy decays exponentially down from its top, over a depth set by
    /// the canopy's frontal area per volume a (Nepf et al. 2007's penetration 0.23 / (C_D a)).
    Exponential,
    None,  ///< the fibers are not felt by the water
};
/// The solver's arithmetic (decision 0007, docs/performance.md).
enum class Precision {
    Double,  ///< the reference: double precision, 8 fibers per SIMD block
    /// The fast path: float, 16 fibers per block, the same equations. Node positions are kept
    /// relative to each fiber's root, so a segment's length holds to float precision (~1e-7 of
    /// the fiber's size) wherever the fiber stands; shapes follow the double path to about 1e-4
    /// of a fiber's length (a test on every shipped scene).
    Single,
};

/// Which build of the solver's kernels runs (docs/performance.md#runtime-dispatch). One binary
/// carries all three on x86-64 and picks at run time; elsewhere only Baseline exists.
enum class InstructionSet {
    Best,      ///< the fastest this processor runs (the default)
    Baseline,  ///< whatever the compiler's own flags give (SSE2 for a plain x86-64 build)
    Avx2,      ///< x86-64-v3: AVX2 and FMA
    Avx512,    ///< x86-64-v4: AVX-512 F, VL, BW, DQ, CD
};

ANEMONE_EXHAUSTIVE_NAMES_BEGIN
constexpr std::string_view nameOf(DragModel v) {
    switch (v) {
        case DragModel::Linear:
            return "linear";
        case DragModel::Quadratic:
            return "quadratic";
    }
    return {};
}
constexpr std::string_view nameOf(DragDirection v) {
    switch (v) {
        case DragDirection::Auto:
            return "auto";
        case DragDirection::Flow:
            return "flow";
        case DragDirection::Normal:
            return "normal";
    }
    return {};
}
constexpr std::string_view nameOf(SeabedFlow v) {
    switch (v) {
        case SeabedFlow::Solid:
            return "solid";
        case SeabedFlow::Open:
            return "open";
    }
    return {};
}
constexpr std::string_view nameOf(BoundaryLayer v) {
    switch (v) {
        case BoundaryLayer::Log:
            return "log";
        case BoundaryLayer::None:
            return "none";
    }
    return {};
}
constexpr std::string_view nameOf(CanopyShelter v) {
    switch (v) {
        case CanopyShelter::Exponential:
            return "exponential";
        case CanopyShelter::None:
            return "none";
    }
    return {};
}
constexpr std::string_view nameOf(SolverMode v) {
    switch (v) {
        case SolverMode::Paper:
            return "paper";
        case SolverMode::Dynamic:
            return "dynamic";
    }
    return {};
}
constexpr std::string_view nameOf(BendingLaw v) {
    switch (v) {
        case BendingLaw::Paper:
            return "paper";
        case BendingLaw::Beam:
            return "beam";
    }
    return {};
}
constexpr std::string_view nameOf(Precision v) {
    switch (v) {
        case Precision::Double:
            return "double";
        case Precision::Single:
            return "single";
    }
    return {};
}
constexpr std::string_view nameOf(InstructionSet v) {
    switch (v) {
        case InstructionSet::Best:
            return "best";
        case InstructionSet::Baseline:
            return "baseline";
        case InstructionSet::Avx2:
            return "avx2";
        case InstructionSet::Avx512:
            return "avx512";
    }
    return {};
}
ANEMONE_EXHAUSTIVE_NAMES_END

/// A setting's valid values: min..max (min itself excluded when minExclusive), in `unit`.
struct SettingRange {
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool minExclusive = false;
    const char* unit = "";

    [[nodiscard]] constexpr bool contains(double v) const {
        return (minExclusive ? v > min : v >= min) && v <= max;
    }
    /// v brought into the range (an excluded min is returned as it is).
    [[nodiscard]] constexpr double clamp(double v) const {
        return v < min ? min : (v > max ? max : v);
    }
};

/// An integer setting's valid values, min..max inclusive.
struct CountRange {
    long long min = 0, max = 0;
    [[nodiscard]] constexpr bool contains(long long v) const { return v >= min && v <= max; }
    [[nodiscard]] constexpr int clamp(long long v) const {
        return static_cast<int>(v < min ? min : (v > max ? max : v));
    }
};

/// The time step the paper uses, s, and the one the relaxation is a fraction of
/// (docs/paper-map.md#relaxation).
inline constexpr double kReferenceTimeStep = 0.05;

struct FluidSettings {
    static constexpr double kInfinity = std::numeric_limits<double>::infinity();
    static constexpr SettingRange kDensityRange{0.0, kInfinity, true, "kg/m^3"};
    static constexpr SettingRange kViscosityRange{0.0, kInfinity, true, "N s/m^2"};
    static constexpr SettingRange kSkinFrictionRange{0.0, 1.0, false, ""};

    double density = 1025.0;     ///< rho, kg/m^3 (sea water; the paper used 1000)
    double viscosity = 1.15e-3;  ///< mu, N s/m^2 (only the quadratic drag uses it)
    DragModel drag = DragModel::Linear;
    Vec3 gravity{0, 0, -9.81};  ///< m/s^2; acts on the difference of fiber and fluid density
    DragDirection dragDirection = DragDirection::Auto;
    /// Normal drag: the skin-friction coefficient C_f along a segment, on its wetted perimeter
    /// pi d: 1/2 rho C_f pi d |V_t| V_t per length (quadratic drag); the linear drag takes the
    /// same share of its normal coefficient, pi C_f / 1.2. 0.01 is a cylinder's at Re ~ 1e4.
    double skinFriction = 0.01;

    /// The direction a bending law drags with (Auto resolved).
    [[nodiscard]] constexpr DragDirection dragDirectionFor(BendingLaw bending) const;
};

struct SolverSettings {
    static constexpr double kInfinity = std::numeric_limits<double>::infinity();
    static constexpr SettingRange kTimeStepRange{1e-6, 10.0, false, "s"};
    static constexpr SettingRange kRelaxationRange{0.0, 1.0, true, ""};
    static constexpr CountRange kIterationsRange{1, 1000};
    static constexpr SettingRange kMaxJointTurnRange{0.0, std::numbers::pi, true, "rad"};
    static constexpr CountRange kSubstepsRange{1, 10000};
    static constexpr SettingRange kStructuralDampingRange{0.0, 100.0, false, ""};
    static constexpr SettingRange kCullSpeedRange{0.0, kInfinity, false, "m/s"};
    static constexpr CountRange kThreadsRange{0, 4096};

    SolverMode mode = SolverMode::Paper;
    /// The paper's bending or a beam's (fixed when the world first steps or is read, like the
    /// precision: it decides how the fibers are packed).
    BendingLaw bending = BendingLaw::Paper;
    /// s, the paper's 50 ms; step() with no argument advances by this
    double timeStep = kReferenceTimeStep;
    /// Fraction of the way to the new equilibrium shape taken per kReferenceTimeStep
    /// (docs/paper-map.md#relaxation). 1 is the paper's literal update, which oscillates under
    /// strong forces; smaller is calmer. For shorter steps the per-step fraction is reduced so
    /// that the response per second of simulated time does not depend on the step.
    double relaxation = 0.5;
    int iterations = 1;  ///< Paper: force/bend/rebuild passes per step
    /// Paper: the largest turn of a joint in one pass, rad (pi = no limit, the literal update).
    /// Under saturating loads it keeps the chain from curling into a folded fixed point.
    double maxJointTurn = 0.15;
    int substeps = 10;  ///< Dynamic: fixed substeps per step (5 ms each for the 50 ms step)
    /// Dynamic: damping ratio of each joint's spring besides the drag's own damping (tissue
    /// losses).
    double structuralDamping = 0.1;
    int threads = 0;  ///< worker threads; 0 = all cores
    /// Culling (docs/paper-map.md#culling), m/s; 0 = off: every singularity reaches every
    /// node, the exact field. Above 0, a local singularity reaches as far as its nominal speed
    /// |Phi| / d^2 stays above this; its contribution is windowed smoothly to zero between half
    /// that reach and the reach, and blocks of fibers beyond it skip it. The field then differs
    /// from the exact one by at most 4 cullSpeed per local singularity, and nothing pops.
    double cullSpeed = 0.0;
    /// Double: the reference; Single: about twice as fast, for games (fixed when the world first
    /// steps or is read).
    Precision precision = Precision::Double;
    /// The kernels' build (not saved in scene files: a property of the machine, not the scene).
    /// A set the processor cannot run falls back to the best it can.
    InstructionSet instructionSet = InstructionSet::Best;
};

constexpr DragDirection FluidSettings::dragDirectionFor(BendingLaw bending) const {
    switch (dragDirection) {
        case DragDirection::Auto:
            switch (bending) {
                case BendingLaw::Paper:
                    return DragDirection::Flow;
                case BendingLaw::Beam:
                    return DragDirection::Normal;
            }
            return DragDirection::Flow;
        case DragDirection::Flow:
        case DragDirection::Normal:
            return dragDirection;
    }
    return dragDirection;
}

/// How the water meets the terrain and the rocks of a scene (docs/flow.md). Nothing here acts
/// without them: the paper's open sea has no floor.
struct SeabedSettings {
    static constexpr double kInfinity = std::numeric_limits<double>::infinity();
    static constexpr SettingRange kRoughnessRange{0.0, kInfinity, true, "m"};
    static constexpr SettingRange kLayerHeightRange{0.0, kInfinity, true, "m"};
    static constexpr SettingRange kWallLayerRange{0.0, kInfinity, true, "m"};
    SeabedFlow flow = SeabedFlow::Solid;
    BoundaryLayer boundaryLayer = BoundaryLayer::Log;
    /// The log law's roughness length z0, m, below `layerHeight`. 0.4 mm is flat sand's, 6 mm
    /// rippled sand's (Soulsby 1997; docs/flow.md#boundary-layer).
    double roughness = 0.0004;
    /// The boundary layer's height delta above the local terrain, m: the free stream from there up
    double layerHeight = 0.5;
    /// The wall layer's thickness, m: within it, the flow's component into the floor or a rock
    /// is taken away smoothly, all of it at the surface.
    double wallLayer = 0.05;
};
/// How the fibers on a terrain slow the current among them (docs/flow.md#canopies). Nothing here
/// acts without a terrain: the canopy's height is measured above it.
struct CanopySettings {
    static constexpr double kInfinity = std::numeric_limits<double>::infinity();
    static constexpr SettingRange kColumnSizeRange{0.0, kInfinity, true, "m"};
    static constexpr SettingRange kDragCoefficientRange{0.0, kInfinity, true, ""};
    CanopyShelter shelter = CanopyShelter::Exponential;
    /// The side of the square columns over the terrain in which the fibers' frontal area is
    /// summed, m: several stems wide, so that a column holds a canopy rather than a stem.
    double columnSize = 0.25;
    /// The canopy's bulk drag coefficient C_D (about 1 for stems and blades in a current).
    double dragCoefficient = 1.0;
};
struct WorldSettings {
    FluidSettings fluid;
    SolverSettings solver;
    SeabedSettings seabed;
    CanopySettings canopy;
};

// ---- the table of settings ---------------------------------------------------------------------

/// What is wrong between settings whose ranges each allow them (the roughness must be below the
/// boundary layer's height), in a sentence that names the keys; empty when nothing is. The scene
/// loader reports it at the key, World's constructor throws std::invalid_argument with it, and
/// Python's keywords and the web page's setSetting refuse with it.
[[nodiscard]] std::string settingsConflict(const WorldSettings& settings);

/// The scene file's sections that hold settings, in the order a file lists them.
inline constexpr std::string_view kSettingSections[] = {"solver", "fluid", "seabed", "canopy"};
/// How a setting is named and described outside C++: the scene file's `[section]` and key (also
/// Python's keyword and settings-dict key), its unit and one line of doc (docs/scene-format.md
/// has a row for each saved one, checked by a test).
struct SettingInfo {
    std::string_view section;  ///< one of kSettingSections
    std::string_view key;
    std::string_view doc;
    /// Written to and read from scene files. Threads and the instruction set are not: they are
    /// the machine's, not the scene's.
    bool saved = true;
};

/// The range of a setting that has none of its own (an enum's names are its range).
struct AnyValue {
    const char* unit = "";
};

/// Calls visit(info, member, range) for every setting of `settings` (a WorldSettings, const or
/// not), in the scene format's order: member is a double, int, enum or Vec3 lvalue; range is a
/// SettingRange (double, Vec3: per component), a CountRange (int) or AnyValue (enum, Vec3). A
/// new setting is a member above and a line here; the loader, the writer, Python and the docs
/// test follow.
template <class Settings, class Visit>
constexpr void forEachSetting(Settings& s, Visit&& visit) {
    using Solver = SolverSettings;
    using Fluid = FluidSettings;
    using Seabed = SeabedSettings;
    using Canopy = CanopySettings;
    visit(SettingInfo{"solver", "mode", "paper (quasi-static) or dynamic"}, s.solver.mode,
          AnyValue{});
    visit(SettingInfo{"solver", "bending", "paper (eq. 10-12) or beam (Euler-Bernoulli)"},
          s.solver.bending, AnyValue{});
    visit(SettingInfo{"solver", "time_step", "the step step() takes with no argument"},
          s.solver.timeStep, Solver::kTimeStepRange);
    visit(SettingInfo{"solver", "relaxation",
                      "paper mode: the fraction of the way to the target "
                      "per 50 ms"},
          s.solver.relaxation, Solver::kRelaxationRange);
    visit(SettingInfo{"solver", "iterations", "paper mode: passes per step"}, s.solver.iterations,
          Solver::kIterationsRange);
    visit(SettingInfo{"solver", "max_joint_turn", "paper mode: a joint's largest turn per pass"},
          s.solver.maxJointTurn, Solver::kMaxJointTurnRange);
    visit(SettingInfo{"solver", "substeps", "dynamic mode: substeps per step"}, s.solver.substeps,
          Solver::kSubstepsRange);
    visit(SettingInfo{"solver", "structural_damping", "dynamic mode: each joint's damping ratio"},
          s.solver.structuralDamping, Solver::kStructuralDampingRange);
    visit(SettingInfo{"solver", "cull_speed",
                      "culling: the speed below which a singularity's "
                      "reach ends; 0 = exact"},
          s.solver.cullSpeed, Solver::kCullSpeedRange);
    visit(SettingInfo{"solver", "precision", "double (the reference) or single (fast)"},
          s.solver.precision, AnyValue{});
    visit(SettingInfo{"solver", "threads", "worker threads; 0 = all cores", false},
          s.solver.threads, Solver::kThreadsRange);
    visit(SettingInfo{"solver", "instruction_set",
                      "the kernels' build: best, baseline, avx2, "
                      "avx512",
                      false},
          s.solver.instructionSet, AnyValue{});
    visit(SettingInfo{"fluid", "density", "rho"}, s.fluid.density, Fluid::kDensityRange);
    visit(SettingInfo{"fluid", "viscosity", "mu; the quadratic drag's Reynolds number"},
          s.fluid.viscosity, Fluid::kViscosityRange);
    visit(SettingInfo{"fluid", "drag", "linear (eq. 9) or quadratic (eq. 6-8)"}, s.fluid.drag,
          AnyValue{});
    visit(SettingInfo{"fluid", "gravity", "acts on the fiber's density less the fluid's"},
          s.fluid.gravity, AnyValue{"m/s^2"});
    visit(SettingInfo{"fluid", "drag_direction",
                      "the flow the drag acts on: auto, flow (the "
                      "paper's) or normal (across the segment)"},
          s.fluid.dragDirection, AnyValue{});
    visit(SettingInfo{"fluid", "skin_friction", "normal drag: C_f along the segment"},
          s.fluid.skinFriction, Fluid::kSkinFrictionRange);
    visit(SettingInfo{"seabed", "flow",
                      "solid (no flow into the terrain and rocks) or "
                      "open (the paper's)"},
          s.seabed.flow, AnyValue{});
    visit(SettingInfo{"seabed", "boundary_layer", "log (the log law over the terrain) or none"},
          s.seabed.boundaryLayer, AnyValue{});
    visit(SettingInfo{"seabed", "roughness", "the log law's roughness length z0"},
          s.seabed.roughness, Seabed::kRoughnessRange);
    visit(SettingInfo{"seabed", "layer_height",
                      "the boundary layer's height above the "
                      "terrain"},
          s.seabed.layerHeight, Seabed::kLayerHeightRange);
    visit(SettingInfo{"seabed", "wall_layer",
                      "the layer in which the flow into a surface is "
                      "taken away"},
          s.seabed.wallLayer, Seabed::kWallLayerRange);
    visit(SettingInfo{"canopy", "shelter",
                      "exponential (the fibers on the terrain slow the "
                      "current among them) or none"},
          s.canopy.shelter, AnyValue{});
    visit(SettingInfo{"canopy", "column_size",
                      "the side of the columns the fibers' frontal area is "
                      "summed in"},
          s.canopy.columnSize, Canopy::kColumnSizeRange);
    visit(SettingInfo{"canopy", "canopy_drag", "the canopy's bulk drag coefficient C_D"},
          s.canopy.dragCoefficient, Canopy::kDragCoefficientRange);
}

}  // namespace anemone
