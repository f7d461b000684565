// The species presets, modelled on the real animals (sizes of adults, SI units). Sources for the
// sizes and colours are general field-guide descriptions; docs/species.md is the reference table.
#include <anemone/model.hpp>

#include <array>

namespace anemone::model {
namespace {

AnemoneSpecies actiniaFragacea() {
    AnemoneSpecies s;
    s.name = "actinia-fragacea";
    s.scientificName = "Actinia fragacea";
    s.commonName = "Strawberry anemone";
    // Column up to 10 cm across and about as high; about 190 short tentacles in six whorls.
    s.footRadius = 0.04;
    s.footHeight = 0.05;
    s.footStiffness = 4e4;
    s.mouthRadius = 0.008;
    s.tentacleBaseRadiusAtMouth = 0.0018;
    s.tentacleBaseRadiusAtRim = 0.0024;
    s.tentacleCount = 0;  // fill: about 190 on a full-size disc
    s.tentacleLengthAtMouth = 0.018;
    s.tentacleLengthAtRim = 0.025;
    s.tentacleTaper = 0.35;
    s.tentacleStiffness = 6e5;
    s.outwardTilt = 0.7;
    s.curl = 0.5;
    // Deep red column with the green spots that give it its name; red tentacles.
    s.columnColour = {0.55f, 0.03f, 0.04f};
    s.columnSpotColour = {0.35f, 0.55f, 0.15f};
    s.discColour = {0.45f, 0.03f, 0.06f};
    s.tentacleBaseColour = {0.6f, 0.04f, 0.06f};
    s.tentacleTipColour = {0.85f, 0.25f, 0.3f};
    s.columnPattern = FiberLook::Pattern::Spots;
    s.columnPatternCells = 14;
    s.tentacleTranslucency = 0.25f;
    s.arrangement = TentacleArrangement::Cycles;  // as the animal carries them
    return s;
}

AnemoneSpecies anthopleuraXanthogrammica() {
    AnemoneSpecies s;
    s.name = "anthopleura-xanthogrammica";
    s.scientificName = "Anthopleura xanthogrammica";
    s.commonName = "Giant green anemone";
    // Oral disc up to 17 cm, column up to 30 cm where the water is calm; many short conical
    // tentacles over the disc. We draw it wide and low, as it sits on open rock: 7 cm of column
    // under a 17 cm disc.
    s.footRadius = 0.085;
    s.footHeight = 0.07;
    s.footStiffness = 2e4;
    // Its mesoglea is stiffer and less extensible than Metridium's (Koehl 1977).
    s.footYoungModulus = 1e5;
    s.tentacleYoungModulus = 3e4;
    s.mouthRadius = 0.02;
    s.tentacleBaseRadiusAtMouth = 0.003;
    s.tentacleBaseRadiusAtRim = 0.004;
    s.tentacleCount = 0;
    s.tentacleLengthAtMouth = 0.025;
    s.tentacleLengthAtRim = 0.03;
    s.tentacleTaper = 0.3;  // conical
    s.tentacleStiffness = 1.5e5;
    s.outwardTilt = 0.9;
    s.curl = 0.3;
    // Green from symbiotic algae: bright green disc and tentacles, olive column studded with
    // paler verrucae (the adhesive warts that hold gravel), drawn as small spots.
    s.columnColour = {0.2f, 0.3f, 0.12f};
    s.columnSpotColour = {0.36f, 0.46f, 0.2f};
    s.columnPattern = FiberLook::Pattern::Spots;
    s.columnPatternCells = 40;
    s.discColour = {0.15f, 0.5f, 0.3f};
    s.tentacleBaseColour = {0.15f, 0.55f, 0.35f};
    s.tentacleTipColour = {0.45f, 0.8f, 0.6f};
    s.tentacleTranslucency = 0.3f;
    s.arrangement = TentacleArrangement::Cycles;  // as the animal carries them
    return s;
}

AnemoneSpecies stomphiaCoccinea() {
    AnemoneSpecies s;
    s.name = "stomphia-coccinea";
    s.scientificName = "Stomphia coccinea";
    s.commonName = "Swimming anemone";
    // Column 2.5 to 5 cm across; up to 96 tentacles.
    s.footRadius = 0.025;
    s.footHeight = 0.035;
    s.footStiffness = 6e4;
    s.mouthRadius = 0.006;
    s.tentacleBaseRadiusAtMouth = 0.0014;
    s.tentacleBaseRadiusAtRim = 0.0018;
    s.tentacleCount = 96;
    s.tentacleLengthAtMouth = 0.015;
    s.tentacleLengthAtRim = 0.02;
    s.tentacleTaper = 0.4;
    s.tentacleStiffness = 7e5;
    s.outwardTilt = 0.6;
    s.curl = 0.4;
    // Orange-red column mottled with white; translucent pinkish tentacles with white bands.
    s.columnColour = {0.8f, 0.25f, 0.1f};
    s.columnSpotColour = {0.95f, 0.9f, 0.85f};
    s.discColour = {0.85f, 0.4f, 0.3f};
    s.tentacleBaseColour = {0.9f, 0.55f, 0.5f};
    s.tentacleTipColour = {0.95f, 0.75f, 0.7f};
    s.tentacleStripes = 3;
    s.stripeColour = {1.0f, 1.0f, 1.0f};
    s.columnPattern = FiberLook::Pattern::Mottle;
    s.columnPatternCells = 22;
    s.tentacleTranslucency = 0.6f;
    s.arrangement = TentacleArrangement::Cycles;  // as the animal carries them
    return s;
}

AnemoneSpecies anthothoeChilensis() {
    AnemoneSpecies s;
    s.name = "anthothoe-chilensis";
    s.scientificName = "Anthothoe chilensis";
    s.commonName = "Striped anemone";
    // Small: column 2 to 3 cm across; slender tentacles.
    s.footRadius = 0.0125;
    s.footHeight = 0.03;
    s.footStiffness = 1.5e5;
    s.mouthRadius = 0.003;
    s.tentacleBaseRadiusAtMouth = 0.0007;
    s.tentacleBaseRadiusAtRim = 0.0009;
    s.tentacleCount = 0;
    s.tentacleLengthAtMouth = 0.012;
    s.tentacleLengthAtRim = 0.015;
    s.tentacleTaper = 0.5;
    s.tentacleStiffness = 3e6;
    s.outwardTilt = 0.8;
    s.curl = 0.6;
    // Olive-green column with orange stripes; whitish translucent tentacles.
    s.columnColour = {0.3f, 0.32f, 0.15f};
    s.columnSpotColour = {0.9f, 0.45f, 0.1f};
    s.discColour = {0.5f, 0.45f, 0.3f};
    s.tentacleBaseColour = {0.8f, 0.78f, 0.7f};
    s.tentacleTipColour = {0.95f, 0.95f, 0.92f};
    s.columnPattern = FiberLook::Pattern::Stripes;
    s.columnPatternCells = 16;
    s.tentacleTranslucency = 0.6f;
    s.arrangement = TentacleArrangement::Cycles;  // as the animal carries them
    return s;
}

const std::array<AnemoneSpecies, 4>& presets() {
    static const std::array<AnemoneSpecies, 4> all{actiniaFragacea(), anthopleuraXanthogrammica(),
                                                   stomphiaCoccinea(), anthothoeChilensis()};
    return all;
}

}  // namespace

std::span<const AnemoneSpecies> anemoneSpecies() {
    return presets();
}

const AnemoneSpecies* findAnemoneSpecies(std::string_view name) {
    for (const AnemoneSpecies& s : presets()) {
        if (s.name == name) return &s;
    }
    return nullptr;
}

}  // namespace anemone::model
