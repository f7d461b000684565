// GLSL 4.50 sources of the renderer. The water colour and the fog are one function shared by the
// background and the surfaces, so that what is far away fades into exactly the water behind it.
#pragma once

namespace anemone::render::glsl {

// The species patterns, shared with the library's C++ (src/skin/pattern_code.inl says how): one
// line of GLSL after kWater in every fragment shader.
#define ANEMONE_PATTERN_CODE(...) #__VA_ARGS__
inline constexpr const char* kPatterns =
#include "../skin/pattern_code.inl"
    ;
#undef ANEMONE_PATTERN_CODE

inline constexpr const char* kWater = R"(
// Shafts of sunlight from the wavy surface: seen from below they fan out from the sun's
// direction, so they are bands of the angle round it, drifting as the waves move, brightest
// towards the sun and looking up. 0 to 1.
float lightShafts(vec3 dir, vec3 sun, float time) {
    vec3 a = normalize(cross(sun, vec3(1.0, 0.0, 0.0))), b = cross(sun, a);
    float angle = atan(dot(dir, b), dot(dir, a));
    float bands = 0.5 * sin(23.0 * angle + 0.31 * time) + 0.3 * sin(37.0 * angle - 0.23 * time + 1.3) +
                  0.2 * sin(61.0 * angle + 0.17 * time + 2.1);
    return smoothstep(0.15, 0.85, bands) * (0.35 + 0.65 * smoothstep(-0.2, 0.9, dot(dir, sun))) *
           smoothstep(-0.45, 0.25, dir.z);
}
// The colour of the water seen along a unit direction: bright turquoise towards the surface,
// deep blue below, a glow around the sun's direction, and, with `shafts` > 0 in a build with
// ANEMONE_DETAIL, shafts of light.
vec3 waterColour(vec3 dir, float time, float shafts) {
    float up = clamp(dir.z * 0.5 + 0.5, 0.0, 1.0);
    vec3 deep = vec3(0.005, 0.045, 0.085);
    vec3 shallow = vec3(0.06, 0.32, 0.40);
    vec3 c = mix(deep, shallow, smoothstep(0.2, 1.0, up));
    vec3 toSun = normalize(vec3(0.25, 0.35, 1.0));
    float sun = max(dot(dir, toSun), 0.0);
    c += vec3(0.10, 0.20, 0.18) * pow(sun, 6.0);
#ifdef ANEMONE_DETAIL
    c += shafts * vec3(0.05, 0.12, 0.11) * lightShafts(dir, toSun, time);
#endif
    return c;
}
vec3 toDisplay(vec3 linear) { return pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)); }
)";

inline constexpr const char* kBackgroundVertex = R"(
out vec2 vNdc;
void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;  // one big triangle
    vNdc = p;
    gl_Position = vec4(p, 1.0, 1.0);
}
)";

inline constexpr const char* kBackgroundFragment = R"(
in vec2 vNdc;
uniform mat4 uInverseViewProjection;
uniform vec3 uEye;
uniform float uTime;
uniform float uShafts;
out vec4 fragColour;
void main() {
    vec4 far = uInverseViewProjection * vec4(vNdc, 1.0, 1.0);
    vec3 dir = normalize(far.xyz / far.w - uEye);
    fragColour = vec4(toDisplay(waterColour(dir, uTime, uShafts)), 1.0);
}
)";

inline constexpr const char* kSurfaceVertex = R"(
layout(location = 0) in vec3 aPositionOlder;
layout(location = 1) in vec3 aPositionNewer;
layout(location = 2) in vec3 aNormalOlder;
layout(location = 3) in vec3 aNormalNewer;
layout(location = 4) in vec3 aColour;
layout(location = 5) in float aScalar;   // fibers: transmitted moment; fish: flex
layout(location = 6) in vec4 aPattern;   // fibers: pattern kind, cos and sin of 2 pi u, v
layout(location = 7) in vec3 aPatternColour;
layout(location = 8) in vec4 aPatternCells;  // tip translucency, cells around, along, variation
layout(location = 9) in float aMouth;        // a column's mouth radius over its disc's
uniform mat4 uViewProjection;
uniform mat4 uModel;
uniform float uBlend;
uniform int uKind;            // 0 static or fiber, 1 swimming fish
uniform float uTime;
uniform int uColourByScalar;
uniform float uScalarMax;
uniform vec3 uTint;
out vec3 vPosition;
out vec3 vNormal;
out vec3 vColour;
out vec3 vSurface;                // cos and sin of 2 pi u, v: continuous across the skin's seam
out vec3 vPatternColour;
flat out float vPatternKind;
flat out vec4 vPatternCells;
flat out float vMouth;
out float vOcclusion;
// Ambient occlusion, with the detail: how much of the water's ambient light reaches this vertex
// (it varies slowly, so per vertex is enough). Rocks and anemone feet are spheres; one of radius
// r whose centre is d away from a point of normal n hides about dot(n, d) r^2 / |d|^3 of its sky
// (its cosine-weighted solid angle). A fiber is shaded towards its root (v = 0), where its
// neighbours and the floor crowd it; the other surfaces have v = 1.
#ifdef ANEMONE_DETAIL
uniform vec4 uOccluders[ANEMONE_MAX_OCCLUDERS];
uniform int uOccluderCount;
uniform float uRootShade;
float ambientOcclusion(vec3 p, vec3 n, float v) {
    float open = 1.0;
    for (int i = 0; i < uOccluderCount; ++i) {
        vec3 d = uOccluders[i].xyz - p;
        float r = uOccluders[i].w, ll = max(dot(d, d), 1e-12);
        open *= 1.0 - clamp(dot(n, d) * r * r / (ll * sqrt(ll)), 0.0, 0.8);
    }
    return open * mix(1.0, mix(0.5, 1.0, smoothstep(0.0, 0.3, v)), uRootShade);
}
#else
float ambientOcclusion(vec3 p, vec3 n, float v) { return 1.0; }
#endif
vec3 ramp(float s) {  // blue, cyan, green, yellow, red
    s = clamp(s, 0.0, 1.0);
    return clamp(vec3(1.5 - abs(4.0 * s - 4.0), 1.5 - abs(4.0 * s - 2.0), 1.5 - abs(4.0 * s)),
                 0.0, 1.0);
}
void main() {
    vec3 p = mix(aPositionOlder, aPositionNewer, uBlend);
    vec3 n = mix(aNormalOlder, aNormalNewer, uBlend);
    if (uKind == 1) {  // the swimming wave of scenery::fishWave, in body lengths
        float flex = aScalar;
        if (aScalar >= 2.0) {  // a pectoral fin (scenery::kPectoralFlex): it rows, 3 beats a second
            float reach = aScalar - 2.0;
            p.z += 0.06 * reach * sin(6.28318530718 * 3.0 * uTime);
            flex = clamp(0.5 - p.x, 0.0, 1.0);
        }
        float phase = 6.28318530718 * (1.5 * p.x - 2.0 * uTime);
        p.y += 0.08 * flex * flex * sin(phase);
        float slope = 0.08 * flex * flex * 6.28318530718 * 1.5 * cos(phase);
        n = vec3(n.x - slope * n.y, n.y, n.z);
    }
    vec4 world = uModel * vec4(p, 1.0);
    vPosition = world.xyz;
    vNormal = mat3(uModel) * n;
    vColour = (uColourByScalar == 1 ? ramp(aScalar / max(uScalarMax, 1e-30)) : aColour) * uTint;
    vSurface = aPattern.yzw;
    vPatternColour = aPatternColour * uTint;
    vPatternKind = uColourByScalar == 1 ? 0.0 : aPattern.x;
    vPatternCells = aPatternCells;
    vMouth = uColourByScalar == 1 ? 0.0 : aMouth;
    vOcclusion = ambientOcclusion(vPosition, normalize(vNormal), aPattern.w);
    gl_Position = uViewProjection * world;
}
)";

inline constexpr const char* kSurfaceFragment = R"(
in vec3 vPosition;
in vec3 vNormal;
in vec3 vColour;
in vec3 vSurface;
in vec3 vPatternColour;
in float vOcclusion;
flat in float vPatternKind;
flat in vec4 vPatternCells;
flat in float vMouth;
uniform vec3 uEye;
uniform float uTime;
uniform float uFogDensity;
uniform float uAlpha;
uniform float uCausticScale;   // caustic cells per metre
uniform float uWrap;           // light wrapped round thin fibers (0: plain Lambert)
uniform float uShafts;         // light shafts in the water (waterColour)
out vec4 fragColour;
// How much of the sun reaches this point: 1 in the light, 0 in a shadow, soft at the edges
// (3 x 3 comparisons, each filtered by the hardware between 4 texels). Built only with
// ANEMONE_SHADOWS; without, everything is in the sun.
#ifdef ANEMONE_SHADOWS
uniform sampler2DShadow uShadowMap;
uniform mat4 uLightViewProjection;
float sunVisibility() {
    vec4 l = uLightViewProjection * vec4(vPosition, 1.0);
    vec3 p = l.xyz / l.w * 0.5 + 0.5;
    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) return 1.0;
    vec2 texel = 1.0 / vec2(textureSize(uShadowMap, 0));
    float sum = 0.0;
    for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) sum += texture(uShadowMap, vec3(p.xy + vec2(x, y) * texel, p.z));
    return sum / 9.0;
}
#else
float sunVisibility() { return 1.0; }
#endif
// Caustics: the bright web a wavy surface focuses onto the floor, as crossing warped ridges that
// drift with time.
float caustic(vec2 p, float t) {
    vec2 q = p * uCausticScale;
    float c = 0.0;
    for (int i = 0; i < 3; ++i) {
        float fi = float(i);
        q += vec2(sin(q.y * 1.3 + t * 0.9 + fi * 1.7), cos(q.x * 1.1 - t * 0.7 + fi * 2.3)) * 0.45;
        c += 1.0 / (1.0 + 12.0 * abs(sin(q.x + fi) * sin(q.y - fi)));
    }
    return pow(c / 3.0, 3.0);
}
// A species' pattern over a fiber's skin (FiberLook::Pattern, in kPatterns): how much of the
// pattern's colour covers this point, 0 to 1, antialiased over a pixel. Cells tile round the skin
// (u) and along it (v).
float patternCover() {
#ifndef ANEMONE_FIBER_DETAIL
    return 0.0;
#endif
    int kind = int(vPatternKind + 0.5);
    if (kind == 0 || kind > 3) return 0.0;
    float around = max(vPatternCells.y, 1.0), along = max(vPatternCells.z, 1.0);
    float u = atan(vSurface.y, vSurface.x) / 6.28318530718 + 0.5;
    // A pixel's size in cells, from the continuous (cos, sin) rather than u, which jumps at the seam.
    float pixel = max(length(fwidth(vSurface.xy)) / 6.28318530718 * around,
                      fwidth(vSurface.z) * along) + 1e-4;
    return patternCoverOnSkin(kind, vec2(u, vSurface.z), around, along, vPatternCells.w, pixel);
}
// Sand (the terrain, kind 4): the ripples a current leaves, about 7 cm apart with wandering crests,
// and scattered pebbles and bits of shell as small domes. Both tilt the normal and change the
// colour; both fade out where they would be finer than a pixel.
void sand(vec2 p, inout vec3 n, inout vec3 colour) {
    vec2 across = normalize(vec2(1.0, 0.3)), along = vec2(-across.y, across.x);
    float s = dot(p, across), t = dot(p, along);
    float phase = 6.28318530718 / 0.07 * s + 1.8 * sin(9.0 * t) + 0.9 * sin(23.0 * t + 11.0 * s);
    float ripples = 1.0 - smoothstep(0.6, 1.6, fwidth(phase));
    float slope = 0.45 * ripples * (cos(phase) + 0.35 * cos(2.0 * phase));  // steeper lee sides
    n = normalize(n - vec3(across * slope, 0.0));
    colour *= 1.0 + 0.1 * ripples * sin(phase);  // crests a little lighter
    vec2 q = p / 0.04;  // cells of 4 cm, one in six with a stone or a shell
    vec2 cell = floor(q);
    float present = step(cellHash(cell, 1e6, 11.0), 0.16);
    vec2 centre = cell + 0.25 + 0.5 * vec2(cellHash(cell, 1e6, 12.0), cellHash(cell, 1e6, 13.0));
    vec2 offset = q - centre;
    // round-ish, each of its own size and lobes
    float radius = (0.06 + 0.14 * cellHash(cell, 1e6, 14.0)) *
                   (1.0 + 0.22 * sin(3.0 * atan(offset.y, offset.x) + 6.3 * cellHash(cell, 1e6, 16.0)));
    float pixel = fwidth(q.x) + 1e-4;
    float cover = present * (1.0 - smoothstep(radius - pixel, radius + pixel, length(offset))) *
                  (1.0 - smoothstep(0.15, 0.4, pixel));
    float tone = cellHash(cell, 1e6, 15.0);
    vec3 stone = tone < 0.6 ? vec3(0.16, 0.15, 0.14) + 0.3 * tone : vec3(0.9, 0.82, 0.76);
    vec2 dome = offset / max(radius, 1e-3);
    n = normalize(mix(n, normalize(vec3(1.2 * dome, 1.0)), cover));
    colour = mix(colour, stone, cover);
}
// A column's top: the oral disc, with faint radial lines and the mouth, a dark slit with paler
// lips, at its centre; and the collar (capitulum) just below the rim, paler than the column
// with a crease under it. vSurface's (cos, sin) shrink to (0, 0) at the disc's centre. `shine`
// scales the highlight: none inside the mouth.
vec3 oralDisc(vec3 colour, inout float shine) {
    if (vMouth <= 0.0) return colour;
    float r = length(vSurface.xy);
    bool disc = vSurface.z > 0.9999 && r < 0.985;
    if (!disc) {
        float collar = smoothstep(0.86, 0.9, vSurface.z) - smoothstep(0.975, 0.995, vSurface.z);
        float crease = 1.0 - smoothstep(0.0, 0.012, abs(vSurface.z - 0.855));
        return colour * (1.0 + 0.25 * collar) * (1.0 - 0.3 * crease);
    }
    float angle = atan(vSurface.y, vSurface.x);
    colour *= 1.0 - 0.12 * smoothstep(0.6, 1.0, cos(48.0 * angle)) * smoothstep(0.2, 0.5, r);
    vec2 slit = vSurface.xy / vMouth * vec2(1.0, 1.8);
    float d = length(slit);
    float pixel = fwidth(d) + 1e-4;
    float lips = 1.0 - smoothstep(1.0 - pixel, 1.0 + pixel, d);
    float opening = 1.0 - smoothstep(0.55 - pixel, 0.55 + pixel, d);
    shine *= 1.0 - opening;
    return colour * mix(1.0, 1.3, lips - opening) * mix(1.0, 0.04, opening);
}
void main() {
    vec3 n = normalize(vNormal);
    vec3 toEye = uEye - vPosition;
    float distance = length(toEye);
    vec3 v = toEye / max(distance, 1e-6);
    if (dot(n, v) < 0.0) n = -n;  // two-sided: ribbons and fins
    vec3 surface = mix(vColour, vPatternColour, patternCover());
    float shine = 1.0;  // the highlight's share
#ifdef ANEMONE_SAND_DETAIL
    sand(vPosition.xy, n, surface);
#endif
#ifdef ANEMONE_FIBER_DETAIL
    surface = oralDisc(surface, shine);
#endif
    vec3 sun = normalize(vec3(0.25, 0.35, 1.0));
    // The sun's light, its caustics and its highlight are what a shadow takes away.
    float visible = sunVisibility();
    // A thin, wet, half-translucent tentacle is lit a little past its terminator ("wrap").
    float diffuse = max((dot(n, sun) + uWrap) / (1.0 + uWrap), 0.0) * visible;
    // A translucent tentacle's thin outer part lets through light from the sun behind it.
#ifdef ANEMONE_FIBER_DETAIL
    float translucent = vPatternCells.x * smoothstep(0.35, 1.0, vSurface.z);
#else
    float translucent = 0.0;
#endif
    diffuse += translucent * 0.6 * max(dot(-n, sun), 0.0) * visible;
    vec3 ambient = mix(vec3(0.05, 0.10, 0.13), vec3(0.30, 0.50, 0.55), 0.5 + 0.5 * n.z);
    float light = caustic(vPosition.xy, uTime) * smoothstep(0.0, 0.6, n.z) * visible;
    vec3 h = normalize(sun + v);
    float specular = pow(max(dot(n, h), 0.0), 48.0) * 0.25 * visible * shine;
    ambient *= (1.0 + 0.5 * translucent) * vOcclusion;
    vec3 colour = surface * (ambient * 0.7 + vec3(0.85, 0.95, 0.92) * diffuse * 0.8 +
                             vec3(0.7, 0.95, 0.85) * light * 0.6) + specular;
    // Water absorbs red first, then green, blue last: per channel, the surface's light is
    // replaced by the water's own colour with distance (the mean of the three rates is the fog's).
    vec3 transmitted = exp(-uFogDensity * distance * vec3(1.45, 0.90, 0.65));
    colour = colour * transmitted + waterColour(-v, uTime, uShafts) * (1.0 - transmitted);
    fragColour = vec4(toDisplay(colour), uAlpha);
}
)";

// The shadow pass writes depth only.
inline constexpr const char* kDepthOnlyFragment = R"(
void main() {}
)";

// Marine snow: round, soft specks a few pixels wide at the subject's distance, fading into the
// water with the same fog as the surfaces.
inline constexpr const char* kSnowVertex = R"(
layout(location = 0) in vec3 aPosition;
uniform mat4 uViewProjection;
uniform vec3 uEye;
uniform float uPointScale;   // pixels for a speck at a distance of one metre
uniform float uFogDensity;
out float vVisibility;
void main() {
    float distance = length(aPosition - uEye);
    gl_PointSize = clamp(uPointScale / max(distance, 1e-6), 1.0, 4.0);
    vVisibility = exp(-uFogDensity * distance) * 0.6;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
)";

inline constexpr const char* kSnowFragment = R"(
in float vVisibility;
out vec4 fragColour;
void main() {
    float r = length(gl_PointCoord - vec2(0.5)) * 2.0;
    if (r > 1.0) discard;
    fragColour = vec4(toDisplay(vec3(0.80, 0.88, 0.84)), vVisibility * (1.0 - r * r));
}
)";

inline constexpr const char* kLineVertex = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aColour;
uniform mat4 uViewProjection;
out vec3 vColour;
void main() {
    vColour = aColour;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
)";

inline constexpr const char* kLineFragment = R"(
in vec3 vColour;
out vec4 fragColour;
void main() { fragColour = vec4(toDisplay(vColour), 1.0); }
)";

}  // namespace anemone::render::glsl
