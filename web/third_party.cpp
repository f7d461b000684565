// The implementations of the single-header libraries that Debian ships compiled, for the
// WebAssembly build (their switches are set in dependencies.cmake).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
