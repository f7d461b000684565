// The implementations of the two single-header libraries that Debian ships compiled, for the
// WebAssembly build (their switches are set in dependencies.cmake).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
