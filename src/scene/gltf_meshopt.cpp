// EXT_meshopt_compression over a finished .glb (gltf_meshopt.hpp). The pass reads only the
// glTF itself: what each buffer view holds comes from the accessors that use it, so it needs
// nothing from the exporter and works on any binary glTF with one buffer.
#include "gltf_meshopt.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <optional>

#if ANEMONE_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

namespace anemone::detail {
#if ANEMONE_HAVE_MESHOPT
namespace {

using Json = nlohmann::json;

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;
constexpr std::uint32_t kBinChunk = 0x004E4942;
constexpr int kTriangles = 4;  // a primitive's default mode
constexpr int kShort = 5122;   // accessor componentTypes
constexpr int kFloat = 5126;
// The mantissa bits that meshoptimizer's exponential filter keeps of keyed translations, the
// exponent shared by a key's three components: 2^-16 of the largest, 4 µm for a root 0.25 m from
// its skeleton's origin.
constexpr int kTranslationBits = 16;

struct Glb {
    Json json;
    std::vector<unsigned char> bin;
};

std::uint32_t readWord(const std::vector<unsigned char>& bytes, std::size_t at) {
    std::uint32_t w = 0;
    std::memcpy(&w, bytes.data() + at, 4);
    return w;
}

void appendWord(std::vector<unsigned char>& bytes, std::uint32_t w) {
    const auto* raw = reinterpret_cast<const unsigned char*>(&w);
    bytes.insert(bytes.end(), raw, raw + 4);
}

std::optional<Glb> parseGlb(const std::vector<unsigned char>& bytes, std::string& error) {
    if (bytes.size() < 20 || readWord(bytes, 0) != kGlbMagic || readWord(bytes, 4) != 2) {
        error = "not a binary glTF 2.0";
        return std::nullopt;
    }
    Glb glb;
    for (std::size_t at = 12; at + 8 <= bytes.size();) {
        const std::size_t length = readWord(bytes, at), type = readWord(bytes, at + 4);
        if (at + 8 + length > bytes.size()) {
            error = "a chunk runs past the end of the file";
            return std::nullopt;
        }
        const auto begin = bytes.begin() + std::ptrdiff_t(at + 8);
        if (type == kJsonChunk) {
            glb.json = Json::parse(begin, begin + std::ptrdiff_t(length), nullptr, false);
        } else if (type == kBinChunk) {
            glb.bin.assign(begin, begin + std::ptrdiff_t(length));
        }
        at += 8 + length;
    }
    if (!glb.json.is_object()) {
        error = "the JSON chunk is missing or not JSON";
        return std::nullopt;
    }
    return glb;
}

std::vector<unsigned char> packGlb(const Glb& glb) {
    std::string text = glb.json.dump();
    while (text.size() % 4 != 0) text.push_back(' ');
    std::vector<unsigned char> bin = glb.bin;
    while (bin.size() % 4 != 0) bin.push_back(0);
    std::vector<unsigned char> out;
    appendWord(out, kGlbMagic);
    appendWord(out, 2);
    appendWord(out, std::uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    appendWord(out, std::uint32_t(text.size()));
    appendWord(out, kJsonChunk);
    out.insert(out.end(), text.begin(), text.end());
    appendWord(out, std::uint32_t(bin.size()));
    appendWord(out, kBinChunk);
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
}

std::size_t componentBytes(int componentType) {
    switch (componentType) {
        case 5120:
        case 5121:
            return 1;
        case 5122:
        case 5123:
            return 2;
        default:  // 5125, 5126
            return 4;
    }
}

std::size_t componentCount(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4" || type == "MAT2") return 4;
    if (type == "MAT3") return 12;  // padded columns of 4 bytes each are not handled: skipped
    return 16;                      // MAT4
}

// What the codec will do with one buffer view, gathered from the accessors that use it.
struct ViewUse {
    enum class Mode { Unused, Attributes, Triangles, Mixed } mode = Mode::Unused;
    std::size_t stride = 0;    // bytes per element
    bool quaternions = true;   // every accessor a normalized 16-bit VEC4 that keys a rotation
    bool translations = true;  // every accessor a float VEC3 that keys a translation
    int accessors = 0;         // that use the view

    void add(Mode m, std::size_t elementStride, bool quaternion, bool translation) {
        ++accessors;
        translations = translations && translation;
        if (mode == Mode::Unused) {
            mode = m;
            stride = elementStride;
        } else if (mode != m || stride != elementStride) {
            mode = Mode::Mixed;
        }
        quaternions = quaternions && quaternion;
    }
};

std::vector<ViewUse> viewUses(const Json& json) {
    const Json& views = json.value("bufferViews", Json::array());
    const Json& accessors = json.value("accessors", Json::array());
    std::vector<ViewUse> uses(views.size());
    std::vector<bool> isIndices(accessors.size(), false);
    std::vector<std::string> keyedPath(accessors.size());  // of the channel a sampler output keys
    for (const Json& mesh : json.value("meshes", Json::array())) {
        for (const Json& p : mesh.value("primitives", Json::array())) {
            if (p.contains("indices") && p.value("mode", kTriangles) == kTriangles) {
                isIndices.at(p["indices"].get<std::size_t>()) = true;
            }
        }
    }
    for (const Json& animation : json.value("animations", Json::array())) {
        const Json& samplers = animation.value("samplers", Json::array());
        for (const Json& channel : animation.value("channels", Json::array())) {
            const Json& sampler = samplers.at(channel["sampler"].get<std::size_t>());
            keyedPath.at(sampler["output"].get<std::size_t>()) =
                channel["target"].value("path", "");
        }
    }
    for (std::size_t a = 0; a < accessors.size(); ++a) {
        const Json& accessor = accessors[a];
        if (!accessor.contains("bufferView") || accessor.contains("sparse")) continue;
        const std::size_t v = accessor["bufferView"];
        const std::size_t element = componentBytes(accessor["componentType"]) *
                                    componentCount(accessor["type"].get<std::string>());
        const std::size_t stride = views.at(v).value("byteStride", element);
        const bool elementAligned = accessor.value("byteOffset", std::size_t(0)) % stride == 0;
        const ViewUse::Mode mode = !elementAligned ? ViewUse::Mode::Mixed
                                   : isIndices[a]  ? ViewUse::Mode::Triangles
                                                   : ViewUse::Mode::Attributes;
        const bool quaternion = keyedPath[a] == "rotation" && accessor["componentType"] == kShort &&
                                accessor.value("normalized", false) && stride == 8;
        const bool translation =
            keyedPath[a] == "translation" && accessor["componentType"] == kFloat && stride == 12;
        uses[v].add(mode, stride, quaternion, translation);
    }
    return uses;
}

// The view's bytes in the codec its use allows, or nothing when it allows none.
std::optional<std::vector<unsigned char>> encode(const ViewUse& use, const unsigned char* data,
                                                 std::size_t bytes, int quaternionBits,
                                                 Json& extension) {
    const std::size_t count = use.stride == 0 ? 0 : bytes / use.stride;
    if (count == 0 || count * use.stride != bytes) return std::nullopt;
    std::vector<unsigned char> out;
    if (use.mode == ViewUse::Mode::Triangles && (use.stride == 2 || use.stride == 4) &&
        count % 3 == 0) {
        std::vector<unsigned int> indices(count);
        for (std::size_t i = 0; i < count; ++i) {
            std::uint32_t index = 0;
            std::memcpy(&index, data + i * use.stride, use.stride);  // little-endian
            indices[i] = index;
        }
        const std::size_t vertices = *std::max_element(indices.begin(), indices.end()) + 1;
        // The codec is made for triangles in the order a vertex cache likes; reordering them
        // changes nothing drawn, but only when the view is one primitive's indices, whole.
        if (use.accessors == 1) {
            meshopt_optimizeVertexCache(indices.data(), indices.data(), count, vertices);
        }
        out.resize(meshopt_encodeIndexBufferBound(count, vertices));
        out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), indices.data(), count));
        extension["mode"] = "TRIANGLES";
    } else if (use.mode == ViewUse::Mode::Attributes && use.stride % 4 == 0 && use.stride <= 256) {
        std::vector<unsigned char> source(data, data + bytes);
        if (use.quaternions) {
            // The filter takes unit quaternions as floats: decode the 16-bit ones first.
            std::vector<float> floats(count * 4);
            for (std::size_t i = 0; i < floats.size(); ++i) {
                std::int16_t c = 0;
                std::memcpy(&c, data + 2 * i, 2);
                floats[i] = std::max(float(c) / 32767.0f, -1.0f);
            }
            meshopt_encodeFilterQuat(source.data(), count, 8, quaternionBits, floats.data());
            extension["filter"] = "QUATERNION";
        } else if (use.translations) {
            std::vector<float> floats(count * 3);
            std::memcpy(floats.data(), data, bytes);
            meshopt_encodeFilterExp(source.data(), count, 12, kTranslationBits, floats.data());
            extension["filter"] = "EXPONENTIAL";
        }
        out.resize(meshopt_encodeVertexBufferBound(count, use.stride));
        out.resize(
            meshopt_encodeVertexBuffer(out.data(), out.size(), source.data(), count, use.stride));
        extension["mode"] = "ATTRIBUTES";
    } else {
        return std::nullopt;
    }
    extension["byteStride"] = use.stride;
    extension["count"] = count;
    return out;
}

constexpr const char* kExtension = "EXT_meshopt_compression";

void addExtension(Json& json, const char* list) {
    Json& names = json[list];
    if (std::find(names.begin(), names.end(), kExtension) == names.end()) {
        names.push_back(kExtension);
    }
}

void removeExtension(Json& json, const char* list) {
    if (!json.contains(list)) return;
    Json& names = json[list];
    names.erase(std::remove(names.begin(), names.end(), kExtension), names.end());
    if (names.empty()) json.erase(list);
}

// One compressed view's bytes decoded, or false.
bool decode(const Json& extension, const std::vector<unsigned char>& bin,
            std::vector<unsigned char>& out) {
    const std::size_t offset = extension.value("byteOffset", std::size_t(0));
    const std::size_t length = extension.at("byteLength");
    const std::size_t count = extension.at("count"), stride = extension.at("byteStride");
    if (offset + length > bin.size()) return false;
    const unsigned char* source = bin.data() + offset;
    out.assign(count * stride, 0);
    const std::string mode = extension.at("mode"), filter = extension.value("filter", "NONE");
    if (mode == "ATTRIBUTES") {
        if (meshopt_decodeVertexBuffer(out.data(), count, stride, source, length) != 0) {
            return false;
        }
        if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), count, stride);
        if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), count, stride);
        if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), count, stride);
        return true;
    }
    if (mode == "TRIANGLES") {
        return meshopt_decodeIndexBuffer(out.data(), count, stride, source, length) == 0;
    }
    return mode == "INDICES" &&
           meshopt_decodeIndexSequence(out.data(), count, stride, source, length) == 0;
}

}  // namespace
#endif

bool meshoptAvailable() {
    return ANEMONE_HAVE_MESHOPT != 0;
}

bool compressWithMeshopt(std::vector<unsigned char>& bytes, int quaternionBits,
                         std::string& error) {
#if ANEMONE_HAVE_MESHOPT
    std::optional<Glb> glb = parseGlb(bytes, error);
    if (!glb) return false;
    Json& json = glb->json;
    if (json.value("buffers", Json::array()).size() != 1) {
        error = "the glTF must have exactly one buffer, the binary chunk";
        return false;
    }
    // The codecs of EXT_meshopt_compression: vertex codec version 0, index codec version 1.
    meshopt_encodeVertexVersion(0);
    meshopt_encodeIndexVersion(1);
    const std::vector<ViewUse> uses = viewUses(json);
    std::vector<unsigned char> bin;  // the new binary chunk
    std::size_t fallbackBytes = 0;   // the decoded views' bytes, in the fallback buffer
    const auto align = [](std::size_t n) { return (n + 15) / 16 * 16; };
    for (std::size_t v = 0; v < uses.size(); ++v) {
        Json& view = json["bufferViews"][v];
        const std::size_t offset = view.value("byteOffset", std::size_t(0));
        const std::size_t length = view["byteLength"];
        if (offset + length > glb->bin.size()) {
            error = fmt::format("buffer view {} runs past the binary chunk", v);
            return false;
        }
        const unsigned char* data = glb->bin.data() + offset;
        while (bin.size() % 4 != 0) bin.push_back(0);
        Json extension = Json::object();
        const std::optional<std::vector<unsigned char>> encoded =
            encode(uses[v], data, length, quaternionBits, extension);
        if (!encoded) {  // stays as it is, in the binary chunk
            view["byteOffset"] = bin.size();
            bin.insert(bin.end(), data, data + length);
            continue;
        }
        extension["buffer"] = 0;
        extension["byteOffset"] = bin.size();
        extension["byteLength"] = encoded->size();
        bin.insert(bin.end(), encoded->begin(), encoded->end());
        view["buffer"] = 1;
        view["byteOffset"] = fallbackBytes;
        view["extensions"][kExtension] = extension;
        fallbackBytes = align(fallbackBytes + length);
    }
    json["buffers"][0]["byteLength"] = bin.size();
    json["buffers"].push_back(
        {{"byteLength", fallbackBytes}, {"extensions", {{kExtension, {{"fallback", true}}}}}});
    addExtension(json, "extensionsUsed");
    addExtension(json, "extensionsRequired");
    glb->bin = std::move(bin);
    bytes = packGlb(*glb);
    return true;
#else
    (void)bytes;
    (void)quaternionBits;
    error = "this build has no meshoptimizer, so it cannot write EXT_meshopt_compression";
    return false;
#endif
}

bool decompressMeshopt(std::vector<unsigned char>& bytes, std::string& error) {
#if ANEMONE_HAVE_MESHOPT
    std::optional<Glb> glb = parseGlb(bytes, error);
    if (!glb) return false;
    Json& json = glb->json;
    std::vector<unsigned char> bin, decoded;
    for (std::size_t v = 0; v < json.value("bufferViews", Json::array()).size(); ++v) {
        Json& view = json["bufferViews"][v];
        while (bin.size() % 16 != 0) bin.push_back(0);
        const std::size_t at = bin.size();
        if (view.contains("extensions") && view["extensions"].contains(kExtension)) {
            if (!decode(view["extensions"][kExtension], glb->bin, decoded) ||
                decoded.size() != view["byteLength"].get<std::size_t>()) {
                error = fmt::format("buffer view {} does not decode", v);
                return false;
            }
            bin.insert(bin.end(), decoded.begin(), decoded.end());
            view["extensions"].erase(kExtension);
            if (view["extensions"].empty()) view.erase("extensions");
        } else {
            const std::size_t offset = view.value("byteOffset", std::size_t(0));
            const std::size_t length = view["byteLength"];
            if (view.value("buffer", 0) != 0 || offset + length > glb->bin.size()) {
                error = fmt::format("buffer view {} is not in the binary chunk", v);
                return false;
            }
            bin.insert(bin.end(), glb->bin.begin() + std::ptrdiff_t(offset),
                       glb->bin.begin() + std::ptrdiff_t(offset + length));
        }
        view["buffer"] = 0;
        view["byteOffset"] = at;
    }
    json["buffers"] = Json::array({{{"byteLength", bin.size()}}});
    removeExtension(json, "extensionsUsed");
    removeExtension(json, "extensionsRequired");
    glb->bin = std::move(bin);
    bytes = packGlb(*glb);
    return true;
#else
    (void)bytes;
    error = "this build has no meshoptimizer, so it cannot read EXT_meshopt_compression";
    return false;
#endif
}

}  // namespace anemone::detail
