// The fluid: a continuous velocity field V(p, t), the sum of Sources, Holes, Whirlwinds and
// Directional fields (paper section 2, eq. 1-5). Singularities are key-framed, may ride on a
// carrier (a fish), and may be driven by the host every frame.
//
// Conventions: SI units, z is up, a local singularity's intensity Phi is in m^3/s (the field is
// about Phi/d^2 far away) and Phi_max in m/s (the speed at the centre).
#pragma once

#include <anemone/obstacles.hpp>
#include <anemone/settings.hpp>
#include <anemone/track.hpp>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace anemone {

enum class SingularityKind {
    Source,       ///< eq. 2: radial, away from the centre for Phi > 0
    Hole,         ///< eq. 3: the negated Source
    Whirlwind,    ///< eq. 4: around the axis R
    Directional,  ///< eq. 5: a global current Phi(p, t) * v
};

ANEMONE_EXHAUSTIVE_NAMES_BEGIN
constexpr std::string_view nameOf(SingularityKind v) {
    switch (v) {
        case SingularityKind::Source:
            return "source";
        case SingularityKind::Hole:
            return "hole";
        case SingularityKind::Whirlwind:
            return "whirlwind";
        case SingularityKind::Directional:
            return "directional";
    }
    return {};
}
ANEMONE_EXHAUSTIVE_NAMES_END

/// One travelling wave added to a Directional intensity:
/// amplitude * cos(k . p - omega t + phase), k = 2 pi / wavelength * direction, omega = 2 pi /
/// period.
struct Wave {
    double amplitude = 0.0;   ///< m/s
    double wavelength = 0.0;  ///< m; 0 = the same at every point
    double period = 0.0;      ///< s; 0 = still in time
    Vec3 direction{1, 0, 0};  ///< direction of travel (normalised when used)
    double phase = 0.0;       ///< rad
};

/// The Directional intensity grows with altitude: Phi is multiplied by
/// max(0, 1 + gain * (z - reference)).
struct AltitudeGrowth {
    double reference = 0.0;  ///< m
    double gain = 0.0;       ///< 1/m; 0 = no growth
};

/// The Directional direction is turned about `axis` by amplitude * sin(2 pi t / period + phase).
struct DirectionSway {
    Vec3 axis{0, 0, 1};
    double amplitude = 0.0;  ///< rad
    double period = 0.0;     ///< s; 0 = no sway
    double phase = 0.0;      ///< rad
};

struct Singularity {
    SingularityKind kind = SingularityKind::Source;
    std::string name;
    /// Centre C, m. In the carrier's frame (x forward, z up) when `carrier` >= 0, else in the
    /// world.
    Track<Vec3> center{Vec3{0, 0, 0}};
    /// Nominal intensity. Local kinds: m^3/s; Directional: m/s. Negative Phi reverses the field
    /// (a Source keyed through zero becomes a Hole, figure 15).
    Track<double> phi{1.0};
    /// Maximum intensity (speed at the centre), m/s, > 0. Local kinds only.
    Track<double> phiMax{1.0};
    /// Whirlwind axis R, or the Directional unit direction v (normalised when used).
    Track<Vec3> axis{Vec3{0, 0, 1}};
    int carrier = -1;  ///< index into FlowField::carriers, or -1

    // Directional only.
    std::vector<Wave> waves;
    AltitudeGrowth altitude;
    DirectionSway sway;
};

/// Something that moves along a key-framed path and carries singularities: a fish. Its frame has
/// x along its velocity (forward), z as close to `up` as possible.
struct Carrier {
    std::string name;
    Track<Vec3> path{Vec3{0, 0, 0}};  ///< m
    Vec3 up{0, 0, 1};
    /// How renderers draw it (never read by the solver): a fish `length` m long, nose forward;
    /// 0 = nothing drawn (a singularity moving on its own path); negative = automatic
    /// (scenery::fishLength).
    struct Look {
        double length = -1.0;
        Colour bodyColour{0.95f, 0.75f, 0.15f}, finColour{0.2f, 0.3f, 0.8f};
    } look;
};

/// A carrier's pose at one time.
struct CarrierPose {
    Vec3 position{0, 0, 0};
    Vec3 forward{1, 0, 0};
    Vec3 left{0, 1, 0};
    Vec3 up{0, 0, 1};
    [[nodiscard]] Vec3 toWorld(Vec3 local) const {
        return position + local.x * forward + local.y * left + local.z * up;
    }
};

// The field equations, one function each, for points in the world. All are finite everywhere:
// at a centre and on a Whirlwind's axis the direction is undefined and the velocity is zero.
// With |Phi| in the denominator (docs/paper-map.md#negative-phi) a negative Phi gives exactly the
// reversed field.

/// eq. 2: Phi / (|Phi|/Phi_max + d^2) * Cp/|Cp|.
[[nodiscard]] Vec3 sourceVelocity(Vec3 point, Vec3 center, double phi, double phiMax);
/// eq. 3: -sourceVelocity.
[[nodiscard]] Vec3 holeVelocity(Vec3 point, Vec3 center, double phi, double phiMax);
/// eq. 4: Phi / (|Phi|/Phi_max + d^2) * (Cp x R)/|Cp x R|, d the distance to the centre. Phi > 0
/// turns clockwise seen from the tip of R (the paper's "+" sign; R x Cp would be
/// counter-clockwise).
[[nodiscard]] Vec3 whirlwindVelocity(Vec3 point, Vec3 center, Vec3 axis, double phi, double phiMax);

namespace detail {
struct SnapshotData;  // src/field/snapshot.hpp
}

/// Every singularity evaluated at one time, flattened for sampling many points: what a solver
/// step reads. Built by FlowField::snapshot; sampled with sampleVelocity. Its layout is the
/// library's own (src/field/snapshot.hpp) and may change.
class FieldSnapshot {
public:
    FieldSnapshot();
    ~FieldSnapshot();
    FieldSnapshot(const FieldSnapshot& other);
    FieldSnapshot& operator=(const FieldSnapshot& other);
    FieldSnapshot(FieldSnapshot&& other) noexcept;
    FieldSnapshot& operator=(FieldSnapshot&& other) noexcept;

    [[nodiscard]] double time() const;
    /// No singularity at all: the field is zero everywhere.
    [[nodiscard]] bool empty() const;
    /// Local singularities (Sources, Holes, Whirlwinds, and their images in a solid seabed's
    /// floor) and Directional fields.
    [[nodiscard]] std::size_t localCount() const;
    [[nodiscard]] std::size_t directionalCount() const;

    /// The arrays, for the library's kernels.
    [[nodiscard]] const detail::SnapshotData& data() const;
    [[nodiscard]] detail::SnapshotData& data();

private:
    std::unique_ptr<detail::SnapshotData> data_;
};

/// V(p) from a snapshot (eq. 1). The scalar reference; solvers use the lane kernel, which computes
/// the same terms.
[[nodiscard]] Vec3 sampleVelocity(const FieldSnapshot& snapshot, Vec3 point);
/// V(p) as the solver sees it with culling at `cullSpeed` m/s (SolverSettings::cullSpeed; 0 =
/// the exact field): within 4 cullSpeed per local singularity of the exact one.
[[nodiscard]] Vec3 sampleVelocity(const FieldSnapshot& snapshot, Vec3 point, double cullSpeed);

/// The fibers standing on a terrain as the water feels them (docs/flow.md#canopies): square
/// columns over the terrain, each with the height h of its canopy above the floor and its
/// shelter s = 5 C_D a h (a the fibers' frontal area per volume, so a h is their frontal area
/// per area of seabed). Below h the current is exp(-s (1 - z / h)) of what it is above, z the
/// height above the floor; h and s are interpolated bilinearly between the columns' centres.
/// A World rebuilds its canopy from its fibers' shapes every step; seabedOf builds one from
/// their rest shapes.
struct Canopy {
    /// Nepf et al. (2007): the canopy's shear-layer vortices reach delta_e = 0.23 / (C_D a) into
    /// it, the depth at which the shear stress has fallen to a tenth of its value at the top. In
    /// a profile u ~ exp(k (z - h)) with a constant mixing length the stress goes as
    /// u'^2 ~ exp(2 k (z - h)), a tenth at h - z = ln(10) / (2 k): k = ln(10) / (2 delta_e), and
    /// s = k h = 5.006 C_D a h.
    static constexpr double kPenetrationDepth = 0.23;  ///< delta_e C_D a
    static constexpr double kShelterPerFrontalDrag = 2.302585092994046 / (2.0 * kPenetrationDepth);

    glm::dvec2 origin{0, 0};   ///< m, the (x, y) of column (0, 0)'s corner: the terrain's origin
    double columnSize = 0.25;  ///< m, the side of a column
    int countX = 0, countY = 0;
    std::vector<double> height;   ///< h per column, (countY x countX) row-major, m; 0: none
    std::vector<double> shelter;  ///< s per column, the same layout

    [[nodiscard]] bool empty() const { return height.empty(); }
};

/// What the water flows round (docs/flow.md): the terrain and rocks, and how it meets them, and
/// the canopy of the fibers that stand on the terrain. The scene loader, World(desc) and
/// Python's WorldDesc set it from the obstacles, the fibers and the SeabedSettings and
/// CanopySettings (seabedOf, anemone/world.hpp); with no obstacles the field is the paper's, bit
/// for bit.
struct Seabed {
    std::shared_ptr<const Obstacles> obstacles;  ///< null or empty: the open sea
    SeabedSettings settings;
    /// null or empty: no canopy. Read only over a terrain (its heights are above the floor).
    std::shared_ptr<const Canopy> canopy;

    /// Whether anything here changes the field: obstacles to flow round, or a terrain for the
    /// boundary layer or a canopy.
    [[nodiscard]] bool shapesTheFlow() const;
    /// The same for a seabed of these obstacles and settings, with a canopy or without.
    [[nodiscard]] static bool shapesTheFlow(const Obstacles& obstacles,
                                            const SeabedSettings& settings, bool canopy);
};

/// The field: singularities and the carriers they ride on, and the seabed it flows over.
class FlowField {
public:
    std::vector<Singularity> singularities;
    std::vector<Carrier> carriers;
    Seabed seabed;

    [[nodiscard]] CarrierPose carrierPose(std::size_t carrier, double time) const;
    /// World-space centre of singularity i at time t (its track, carried if it rides a carrier).
    [[nodiscard]] Vec3 centerAt(std::size_t singularity, double time) const;
    /// Evaluates every track and carrier at time t.
    [[nodiscard]] FieldSnapshot snapshot(double time) const;
    /// Fills an existing snapshot (keeps its capacity: no allocation once warmed up).
    void snapshot(double time, FieldSnapshot& out) const;
    /// V(p, t), eq. 1. Convenient; for many points take one snapshot and sample it.
    [[nodiscard]] Vec3 velocityAt(Vec3 point, double time) const;
    /// Largest end time of all tracks, s.
    [[nodiscard]] double animationLength() const;
};

}  // namespace anemone
