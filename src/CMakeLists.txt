# The core library: field, fibers, solver. Depends on glm and oneTBB only; no I/O.
add_library(anemone
  field/track.cpp
  field/field.cpp
  field/culling.cpp
  field/seabed.cpp
  field/canopy.cpp
  field/marine_snow.cpp
  fiber/fiber.cpp
  fiber/fiber_solver.cpp
  fiber/fiber_pass_avx2.cpp
  fiber/fiber_pass_avx512.cpp
  core/instruction_set.cpp
  collision/contact_response.cpp
  fiber/packing.cpp
  world/world.cpp
  world/builders.cpp
  world/families.cpp
  model/phyllotaxis.cpp
  model/species.cpp
  model/anemone.cpp
  model/seagrass.cpp
  model/guided_plant.cpp
  skin/skin.cpp
  skin/pattern.cpp
  scenery/scenery.cpp
  collision/obstacles.cpp
)
add_library(anemone::anemone ALIAS anemone)
target_include_directories(anemone PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(anemone PUBLIC glm::glm anemone_build_flags PRIVATE TBB::tbb)
target_compile_features(anemone PUBLIC cxx_std_20)
anemone_strict_warnings(anemone)
# The hot loops vectorise only when sqrt need not set errno and a division guarded by a select
# may be computed speculatively. Neither flag changes the result of any IEEE operation.
target_compile_options(anemone PRIVATE -fno-math-errno -fno-trapping-math)
# No fused multiply-adds in the solver's pass: the baseline x86-64 build has none, so with this
# the AVX2 and AVX-512 builds of the pass give the same bits as the baseline, on any machine
# (docs/performance.md#runtime-dispatch). Vector width changes no IEEE result by itself. Each
# build is its own file, so that they compile in parallel.
set_source_files_properties(fiber/fiber_solver.cpp fiber/fiber_pass_avx2.cpp
  fiber/fiber_pass_avx512.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
set_target_properties(anemone PROPERTIES EXPORT_NAME anemone POSITION_INDEPENDENT_CODE ON)

# Files written whole or not at all, through temporaries nobody else can steer: for every layer
# that writes files (the scene layer's exports, the renderer's PNGs, the command-line tool).
add_library(anemone_io STATIC io/replace_file.cpp)
target_link_libraries(anemone_io PRIVATE fmt::fmt anemone_build_flags)
target_compile_features(anemone_io PUBLIC cxx_std_20)
anemone_strict_warnings(anemone_io)
set_target_properties(anemone_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)

# The scene layer: scene files (TOML) with diagnostics, on top of the core.
add_library(anemone_scene
  scene/diagnostics.cpp
  scene/scene_reader.cpp
  scene/scene_loader.cpp
  scene/skeleton_import.cpp
  scene/input_file.cpp
  scene/toml_nesting.cpp
  scene/scene_cost.cpp
  scene/scene_writer.cpp
  scene/animation_export.cpp
  scene/gltf_export.cpp
  scene/gltf_meshopt.cpp
  scene/point_cache_export.cpp
  scene/usd_export.cpp
  scene/simulation_file.cpp
  scene/output_file.cpp
)
add_library(anemone::scene ALIAS anemone_scene)
target_include_directories(anemone_scene PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(anemone_scene PUBLIC anemone
  PRIVATE anemone_io tomlplusplus::tomlplusplus fmt::fmt tinyobjloader::tinyobjloader_double TinyGLTF::TinyGLTF
  nlohmann_json::nlohmann_json PkgConfig::STB)
# EXT_meshopt_compression for the glTF export, where meshoptimizer is built (not for the web).
if(TARGET meshoptimizer::meshoptimizer)
  target_link_libraries(anemone_scene PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(anemone_scene PRIVATE ANEMONE_HAVE_MESHOPT=1)
else()
  target_compile_definitions(anemone_scene PRIVATE ANEMONE_HAVE_MESHOPT=0)
endif()
anemone_strict_warnings(anemone_scene)
set_target_properties(anemone_scene PROPERTIES EXPORT_NAME scene POSITION_INDEPENDENT_CODE ON)

# The renderer: OpenGL 4.5 through epoxy, offscreen contexts from EGL (no display needed).
if(ANEMONE_BUILD_RENDER)
  add_library(anemone_render
    render/context.cpp
    render/renderer.cpp
  )
  add_library(anemone::render ALIAS anemone_render)
  target_include_directories(anemone_render PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(anemone_render PUBLIC anemone
    PRIVATE anemone_io PkgConfig::EPOXY PkgConfig::STB OpenGL::EGL fmt::fmt)
  anemone_strict_warnings(anemone_render)
  set_target_properties(anemone_render PROPERTIES EXPORT_NAME render POSITION_INDEPENDENT_CODE ON)
  set(anemone_render_target anemone_render)
endif()

# The flow as OpenVDB grids (anemone/velocity_grid.hpp), apart so that only its users link OpenVDB.
if(ANEMONE_BUILD_VDB)
  add_library(anemone_vdb vdb/velocity_grid.cpp)
  add_library(anemone::vdb ALIAS anemone_vdb)
  target_include_directories(anemone_vdb PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(anemone_vdb PUBLIC anemone PRIVATE OpenVDB::openvdb TBB::tbb fmt::fmt)
  anemone_strict_warnings(anemone_vdb)
  set_target_properties(anemone_vdb PROPERTIES EXPORT_NAME vdb POSITION_INDEPENDENT_CODE ON)
  set(anemone_vdb_target anemone_vdb)
endif()

install(TARGETS anemone anemone_io anemone_scene ${anemone_render_target} ${anemone_vdb_target} EXPORT anemoneTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
