# The WebAssembly module and the playground page (docs/web.md). Configured by the `web` preset,
# built by scripts/web, which also copies the page and three.js next to the module.
set(ANEMONE_WEB_OUTPUT ${PROJECT_SOURCE_DIR}/build/web CACHE PATH "Where the site is assembled")

# The scene layer and the bindings catch exceptions (a bad scene is a diagnostic, never an
# abort). The core is left without: its hot loops pay for every landing pad when catching is on.
foreach(target anemone_scene anemone_web_third_party)
  target_compile_options(${target} PRIVATE -sDISABLE_EXCEPTION_CATCHING=0)
endforeach()

add_executable(anemone_web bindings.cpp)
target_link_libraries(anemone_web PRIVATE anemone anemone_scene)
target_compile_options(anemone_web PRIVATE -sDISABLE_EXCEPTION_CATCHING=0)
anemone_strict_warnings(anemone_web)
# MODULARIZE: the module is a factory, createAnemone(), loaded the same way by a <script> tag
# and by node's require. Memory grows on demand up to wasm32's 4 GiB.
target_link_options(anemone_web PRIVATE --bind -sMODULARIZE=1 -sEXPORT_NAME=createAnemone
  -sENVIRONMENT=web,node -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=4GB
  -sDISABLE_EXCEPTION_CATCHING=0)
set_target_properties(anemone_web PROPERTIES OUTPUT_NAME anemone SUFFIX .js
  RUNTIME_OUTPUT_DIRECTORY ${ANEMONE_WEB_OUTPUT})
