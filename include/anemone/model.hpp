// Modelling: anemones (a foot and tentacles placed by collision-based spiral phyllotaxis), the
// species presets, seagrass. Everything here only builds FiberDescs into a WorldDesc; the solver
// animates them like any fiber.
#pragma once

#include <anemone/enum_names.hpp>
#include <anemone/world.hpp>

#include <glm/vec2.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anemone::model {

using Vec2 = glm::dvec2;
using anemone::Colour;

// ---- phyllotaxis ------------------------------------------------------------------------------

/// Where the tentacle bases go on the oral disc.
struct PhyllotaxisParams {
    double mouthRadius = 0.01;              ///< m: no base inside it
    double discRadius = 0.05;               ///< m: every base lies inside it (the foot's radius)
    double baseRadiusAtMouth = 0.002;       ///< m: a base's radius next to the mouth...
    double baseRadiusAtRim = 0.003;         ///< ...and at the rim, linear in between
    int count = 0;                          ///< bases wanted; 0 = fill the disc
    double divergence = 2.399963229728653;  ///< rad between consecutive bases (the golden angle)
};

struct DiscLayout {
    std::vector<Vec2> centers;  ///< m, in the disc's plane, placement order (spiral: from the
                                ///< mouth out; cycles: from the rim in)
    std::vector<double> radii;  ///< m
    /// Area of the bases over the area of the annulus between mouth and rim.
    [[nodiscard]] double packingDensity(const PhyllotaxisParams& params) const;
};

/// Collision-based spiral phyllotaxis (Fowler, Prusinkiewicz and Battjes 1992): bases are placed
/// one by one, each turned by the divergence angle from the previous, at the smallest distance
/// from the centre where it touches no base placed before, until `count` are placed or no base
/// fits inside the rim any more. Deterministic: the same parameters give the same layout.
[[nodiscard]] DiscLayout spiralPhyllotaxis(const PhyllotaxisParams& params);

/// Tentacle bases in cycles, as most anemones carry them: rings of bases from the rim inwards,
/// the first touching the rim, each as full as its circumference allows with a little room
/// between neighbours (and as much to the ring outside it), turned half a spacing from that
/// ring, until the next would reach into the mouth or `count` bases are placed (the last ring
/// then holds the rest, evenly spaced). The divergence is not used. Deterministic.
[[nodiscard]] DiscLayout tentacleCycles(const PhyllotaxisParams& params);

/// How a species' tentacle bases are laid out on its oral disc.
enum class TentacleArrangement {
    Spiral,  ///< spiralPhyllotaxis, the paper's (its figure 4)
    Cycles,  ///< tentacleCycles, from the rim inwards
};

ANEMONE_EXHAUSTIVE_NAMES_BEGIN
constexpr std::string_view nameOf(TentacleArrangement v) {
    switch (v) {
        case TentacleArrangement::Spiral:
            return "spiral";
        case TentacleArrangement::Cycles:
            return "cycles";
    }
    return {};
}
ANEMONE_EXHAUSTIVE_NAMES_END

// ---- species ---------------------------------------------------------------------------------

/// Settings shared by every anemone of a species (sizes in metres, for an adult).
struct AnemoneSpecies {
    std::string name;  ///< the key used in scene files, e.g. "actinia-fragacea"
    std::string scientificName, commonName;
    // The foot (column): one wide fiber from the ground to the oral disc.
    double footRadius = 0.04, footHeight = 0.05;
    int footNodes = 10;
    double footStiffness = 2e6, footExponent = 2.0;
    double footYoungModulus = 1e4;  ///< Pa, the beam law's (docs/species.md#materials)
    // The oral disc and the tentacles on it.
    double mouthRadius = 0.008;
    double tentacleBaseRadiusAtMouth = 0.002, tentacleBaseRadiusAtRim = 0.0025;
    int tentacleCount = 0;  ///< 0 = fill the disc
    TentacleArrangement arrangement = TentacleArrangement::Spiral;
    double tentacleLengthAtMouth = 0.02, tentacleLengthAtRim = 0.025;
    int tentacleNodes = 10;
    double tentacleTaper = 0.4;  ///< tip radius over base radius
    double tentacleStiffness = 5e5, tentacleExponent = 2.0;
    double tentacleYoungModulus = 1e4;  ///< Pa, the beam law's (docs/species.md#materials)
    double tentacleDensity = 1040.0;    ///< kg/m^3 (sea water is 1025)
    double outwardTilt = 0.5;           ///< rad: rim tentacles lean out this much; mouth ones stand
    double curl = 0.4;                  ///< rad: extra outward turn from base to tip
    // Look (for renderers and exports).
    Colour columnColour{0.6f, 0.05f, 0.05f}, columnSpotColour{0.2f, 0.6f, 0.2f};
    Colour discColour{0.5f, 0.05f, 0.08f};
    Colour tentacleBaseColour{0.6f, 0.05f, 0.08f}, tentacleTipColour{0.8f, 0.2f, 0.25f};
    int tentacleStripes = 0;  ///< bands along a tentacle, 0 = a plain gradient
    Colour stripeColour{1.0f, 1.0f, 1.0f};
    /// The column's pattern in columnSpotColour, with that many cells around it (FiberLook).
    FiberLook::Pattern columnPattern = FiberLook::Pattern::None;
    int columnPatternCells = 0;
    float tentacleTranslucency = 0.0f;  ///< FiberLook::tipTranslucency
};

/// The presets: the paper's four species, modelled on the real animals (docs/species.md).
[[nodiscard]] std::span<const AnemoneSpecies> anemoneSpecies();
/// A preset by name, or nullptr.
[[nodiscard]] const AnemoneSpecies* findAnemoneSpecies(std::string_view name);

/// Where the fibers of one anemone are in a WorldDesc.
struct AnemoneFibers {
    FiberId foot = 0;
    FiberId firstTentacle = 0;
    int tentacleCount = 0;
    DiscLayout layout;
};

struct AnemonePlacement {
    Vec3 position{0, 0, 0};  ///< m, where the foot stands
    double scale = 1.0;      ///< size relative to the species' adult
    double yaw = 0.0;        ///< rad about z
    std::uint64_t seed = 1;  ///< varies tentacle lengths a little (+-5 %) and the spiral's phase
    int tentacleCount = -1;  ///< overrides the species' count when >= 0 (0 = fill)
    std::optional<TentacleArrangement> arrangement;  ///< overrides the species'
};

/// Adds an anemone: the foot, then its tentacles anchored on the foot's top node.
AnemoneFibers addAnemone(WorldDesc& world, const AnemoneSpecies& species,
                         const AnemonePlacement& placement);

/// Up to `count` points in a rectangle, at least `spacing` apart, none within `clearance` of a
/// rock, standing on the terrain (z = ground + center.z): dart throwing from `seed`. Fewer are
/// returned when they do not fit.
struct ScatterParams {
    Vec3 center{0, 0, 0};
    double sizeX = 1.0, sizeY = 1.0;  ///< m
    int count = 10;
    double spacing = 0.1;    ///< m
    double clearance = 0.0;  ///< m from rocks
    std::uint64_t seed = 1;
    const Obstacles* ground = nullptr;
};
[[nodiscard]] std::vector<Vec3> scatterOnGround(const ScatterParams& params);

// ---- seagrass ---------------------------------------------------------------------------------

/// Seagrass modelled on Zostera marina (eelgrass): shoots of a few long, thin, flat blades.
struct SeagrassParams {
    double bladeLength = 0.5;        ///< m (Zostera: 0.2 to 1.2)
    double bladeLengthJitter = 0.3;  ///< relative spread
    double bladeWidth = 0.006;       ///< m (Zostera: 2 to 12 mm); drag and stiffness use half of it
    int bladeNodes = 12;
    int bladesPerShoot = 4;  ///< (Zostera: 3 to 7)
    double stiffness = 1.5e6;
    double exponent = 2.0;
    /// The beam law's material and section: a Zostera leaf (docs/species.md#materials).
    double youngModulus = 5e8;     ///< Pa
    double bladeThickness = 3e-4;  ///< m
    double density = 950.0;        ///< kg/m^3: air lacunae make the blades float upright
    double spread = 0.25;          ///< rad: how far the blades of a shoot fan out
    Colour baseColour{0.18f, 0.35f, 0.1f}, tipColour{0.45f, 0.6f, 0.2f};
};

/// A rectangular meadow: shoots on a jittered grid with `shootsPerSquareMetre`, from `seed`.
struct MeadowParams {
    Vec3 center{0, 0, 0};               ///< with `ground`, z is the height above it
    const Obstacles* ground = nullptr;  ///< shoots stand on its terrain and never inside its rocks
    double sizeX = 1.0, sizeY = 1.0;    ///< m
    double shootsPerSquareMetre = 100.0;
    std::uint64_t seed = 1;
};

/// Adds the meadow's blades (each a free fiber) and returns how many.
std::size_t addSeagrassMeadow(WorldDesc& world, const SeagrassParams& grass,
                              const MeadowParams& meadow);
/// Shoots along x and y that addSeagrassMeadow places (one per cell of a jittered grid; as
/// doubles, so that a caller can refuse a meadow of a hostile size before it is built).
[[nodiscard]] std::array<double, 2> meadowShootCounts(const MeadowParams& meadow);

// ---- plants from guide fibers (figure 18) ----------------------------------------------------

/// A plant of a few simulated guide fibers and many more interpolated from them (the paper's
/// figure 18: about 50 guides of constant radius 3, 10 nodes spaced 5; here in mm and cm).
struct GuidedPlantParams {
    Vec3 center{0, 0, 0};
    double radius = 0.15;  ///< m: roots lie on a disc this wide
    int guides = 50;
    int interpolated = 200;  ///< fibers interpolated from the three nearest guides
    int nodeCount = 10;
    double segmentLength = 0.05;  ///< m
    double fiberRadius = 0.003;   ///< m
    double stiffness = 4e6;
    double exponent = 2.0;
    double youngModulus = 1e7;  ///< Pa, the beam law's: a kelp stipe's (docs/species.md#materials)
    double density = 1100.0;    ///< kg/m^3: heavier than water, the stems droop under gravity
    double lean = 0.5;          ///< rad: stems lean outward by up to this much
    std::uint64_t seed = 1;
    Colour baseColour{0.25f, 0.3f, 0.1f}, tipColour{0.55f, 0.65f, 0.25f};
};

struct GuidedPlantFibers {
    FiberId firstGuide = 0, firstInterpolated = 0;
    int guides = 0, interpolated = 0;
};

GuidedPlantFibers addGuidedPlant(WorldDesc& world, const GuidedPlantParams& params);

}  // namespace anemone::model
