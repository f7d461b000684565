// The species patterns (FiberLook::Pattern), written once in the language C++ with glm and GLSL
// share, and compiled twice: into the surface shader as text (src/render/shaders.hpp), and into
// the library as C++ (src/skin/pattern.cpp) for the glTF export's textures, so that both draw the
// same spots, blotches and stripes. Whoever includes this file defines ANEMONE_PATTERN_CODE(...)
// first: to its argument for C++, to the argument as a string for GLSL. So: no preprocessor
// lines inside, float literals with an f (C++ would make them double), no swizzles (glm has
// them only as functions), and no top-level comma outside parentheses.
ANEMONE_PATTERN_CODE(

// A value in [0, 1) per cell of a pattern, the same for cells a whole turn (around) apart.
float cellHash(vec2 cell, float around, float seed) {
    vec3 p = fract(vec3(mod(cell.x, around), cell.y, seed) * vec3(0.1031f, 0.1030f, 0.0973f));
    p += dot(p, vec3(p.y, p.x, p.z) + 33.33f);
    return fract((p.x + p.y) * p.z);
}

float valueNoise(vec2 q, float around, float seed) {
    vec2 i = floor(q);
    vec2 f = fract(q);
    f = f * f * (3.0f - 2.0f * f);
    return mix(mix(cellHash(i, around, seed), cellHash(i + vec2(1.0f, 0.0f), around, seed), f.x),
               mix(cellHash(i + vec2(0.0f, 1.0f), around, seed),
                   cellHash(i + vec2(1.0f, 1.0f), around, seed), f.x),
               f.y);
}

// How much of pattern `kind`'s colour covers the point q of a skin, 0 to 1, q in cells (round
// the skin, along it), antialiased over `pixel` cells; `variation` (the animal's, in [0, 1))
// seeds where spots and blotches fall and turns the stripes.
float patternCoverAt(int kind, vec2 q, float around, float variation, float pixel) {
    float seed = 61.0f * variation;
    if (kind == 1) {  // spots: one per cell, inside it, of varied size
        vec2 cell = floor(q);
        vec2 centre = cell + 0.3f + 0.4f * vec2(cellHash(cell, around, seed + 1.0f),
                                                cellHash(cell, around, seed + 2.0f));
        float radius = 0.12f + 0.08f * cellHash(cell, around, seed + 3.0f);
        return 1.0f - smoothstep(radius - pixel, radius + pixel, length(q - centre));
    }
    if (kind == 2) {  // mottle: blotches where two octaves of noise are high
        float m = 0.65f * valueNoise(q, around, seed + 4.0f) +
                  0.35f * valueNoise(2.0f * q, 2.0f * around, seed + 5.0f);
        return smoothstep(0.6f - pixel, 0.6f + pixel, m);
    }
    if (kind == 3) {  // stripes along the fiber, a third of each cell wide
        float s = abs(fract(q.x + variation) - 0.5f);
        return 1.0f - smoothstep(0.17f - pixel, 0.17f + pixel, s);
    }
    return 0.0f;
}

// The same at a skin's (u round, v along), with `around` and `along` cells, and none on a
// column's top (v above 0.9, the collar and the disc).
float patternCoverOnSkin(int kind, vec2 uv, float around, float along, float variation,
                         float pixel) {
    float cover = patternCoverAt(kind, vec2(uv.x * around, uv.y * along), around, variation, pixel);
    return cover * (1.0f - smoothstep(0.9f, 0.97f, uv.y));
}

)
