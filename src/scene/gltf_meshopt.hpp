// EXT_meshopt_compression as a pass over a finished .glb, as gltfpack does it: the buffer views
// that meshoptimizer's codecs take are encoded into the binary chunk, and a fallback buffer with
// no data stands for their decoded bytes (docs/decisions/0004-gltf-export.md).
#pragma once

#include <string>
#include <vector>

namespace anemone::detail {

/// Whether this build can compress (the native build links Debian's meshoptimizer; the
/// WebAssembly build does not).
bool meshoptAvailable();

/// Rewrites `glb` in place with EXT_meshopt_compression:
/// - triangle lists' index views in the TRIANGLES codec;
/// - vertex attributes and animation keys in the ATTRIBUTES codec, rotations that are normalized
///   16-bit quaternions through its QUATERNION filter (lossy: `quaternionBits` bits);
/// - a view whose elements are not 4-byte multiples, or shared by accessors of different sizes,
///   stays as it is.
/// The extension is required, since the fallback buffer holds no data. False with `error` when
/// `glb` is not a well-formed binary glTF or this build has no meshoptimizer.
bool compressWithMeshopt(std::vector<unsigned char>& glb, int quaternionBits, std::string& error);

/// The inverse, for tests: `glb` with every EXT_meshopt_compression view decoded by
/// meshoptimizer's decoders into one plain binary chunk, and the extension gone.
bool decompressMeshopt(std::vector<unsigned char>& glb, std::string& error);

}  // namespace anemone::detail
