# The libraries of the WebAssembly build. em++ compiles against its own C and C++ library, so it
# must not see /usr/include (glibc's headers); it sees Debian's header-only libraries through a
# folder of links to them instead. fmt is used header-only. oneTBB is not used: the web build is
# single-threaded (ANEMONE_SERIAL, src/core/parallel.hpp). tinygltf and tinyobjloader, compiled
# libraries natively, are compiled here from their headers (third_party.cpp).
set(anemone_host_headers ${CMAKE_BINARY_DIR}/host-include)
file(MAKE_DIRECTORY ${anemone_host_headers})
foreach(entry glm toml++ fmt nlohmann stb tiny_gltf.h tiny_obj_loader.h)
  if(NOT EXISTS /usr/include/${entry})
    message(FATAL_ERROR "web build: /usr/include/${entry} is missing (scripts/install-deps installs it)")
  endif()
  file(CREATE_LINK /usr/include/${entry} ${anemone_host_headers}/${entry} SYMBOLIC)
endforeach()

function(anemone_header_library target)
  add_library(${target} INTERFACE IMPORTED GLOBAL)
  target_include_directories(${target} SYSTEM INTERFACE ${anemone_host_headers})
endfunction()
anemone_header_library(glm::glm)
anemone_header_library(tomlplusplus::tomlplusplus)
anemone_header_library(fmt::fmt)
anemone_header_library(nlohmann_json::nlohmann_json)
# stb_image_write (the glTF export's textures), its implementation in third_party.cpp.
add_library(PkgConfig::STB INTERFACE IMPORTED GLOBAL)
target_include_directories(PkgConfig::STB SYSTEM INTERFACE ${anemone_host_headers}/stb)
target_link_libraries(PkgConfig::STB INTERFACE anemone_web_third_party)
target_compile_definitions(fmt::fmt INTERFACE FMT_HEADER_ONLY)
add_library(TBB::tbb INTERFACE IMPORTED GLOBAL)

add_library(anemone_web_third_party STATIC ${CMAKE_CURRENT_LIST_DIR}/third_party.cpp)
target_include_directories(anemone_web_third_party SYSTEM PUBLIC ${anemone_host_headers})
# Every file that includes tiny_gltf.h must see the same switches: they change its classes.
# Skeletons and exports carry no images, so none is ever decoded or encoded.
target_compile_definitions(anemone_web_third_party PUBLIC TINYOBJLOADER_USE_DOUBLE
  TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE)
anemone_header_library(tinyobjloader::tinyobjloader_double)
target_link_libraries(tinyobjloader::tinyobjloader_double INTERFACE anemone_web_third_party)
anemone_header_library(TinyGLTF::TinyGLTF)
target_link_libraries(TinyGLTF::TinyGLTF INTERFACE anemone_web_third_party)
