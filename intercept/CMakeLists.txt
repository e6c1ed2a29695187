# The generated entry-point list (one line per registry command).
set(RESTYLE_GL_XML /usr/share/khronos-api/gl.xml)
set(RESTYLE_GLX_XML /usr/share/khronos-api/glx.xml)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/entrypoints.inc
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_entrypoints.py
          ${CMAKE_CURRENT_BINARY_DIR}/entrypoints.inc ${RESTYLE_GL_XML} ${RESTYLE_GLX_XML}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_entrypoints.py ${RESTYLE_GL_XML} ${RESTYLE_GLX_XML}
  COMMENT "Generating GL/GLX entry points from the Khronos registry")
add_custom_target(restyle_entrypoints DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/entrypoints.inc)

# The state mirror: no GL calls, no process-wide state (layer.h's functions
# are provided by layer.cpp in the library, and by a fake sink in tests).
add_library(restyle_mirror STATIC assemble.cpp convert.cpp mirror.cpp mirror_arrays.cpp mirror_captured.cpp glsl/camera.cpp)
target_link_libraries(restyle_mirror PUBLIC restyle_scene PRIVATE restyle_warnings)
set_target_properties(restyle_mirror PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

add_library(restyle_layer SHARED
  ${CMAKE_CURRENT_BINARY_DIR}/entrypoints.inc
  entrypoints.cpp
  dispatch.cpp
  dlsym.cpp
  layer.cpp
  hooks_immediate.cpp
  hooks_arrays.cpp
  hooks_buffers.cpp
  hooks_lists.cpp
  hooks_state.cpp
  hooks_textures.cpp
  textures.cpp
  hooks_frame.cpp
  hooks_skip.cpp
  skip.cpp
  glsl/hooks_stage.cpp
  glsl/capture.cpp
  glsl/inputs.cpp
  glsl/shadow.cpp
  empty.cpp
  hooks_glx.cpp
  hooks_egl.cpp
  hooks_osmesa.cpp
  present.cpp
  inplace.cpp
  inplace_shader.cpp
  frame_image.cpp
  overlay.cpp
  control.cpp
)
set_target_properties(restyle_layer PROPERTIES
  OUTPUT_NAME restyle
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/librestyle.map)
target_include_directories(restyle_layer PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(restyle_layer PRIVATE restyle_mirror restyle_scene restyle_export_mesh restyle_vk restyle_info restyle_warnings nlohmann_json::nlohmann_json
  Threads::Threads ${CMAKE_DL_LIBS})
# The overlay's window: its own X connection (xcb; SHAPE for click-through).
pkg_check_modules(XCB REQUIRED IMPORTED_TARGET xcb xcb-shape)
target_link_libraries(restyle_layer PRIVATE PkgConfig::XCB)
# The layer lives inside someone else's process: its C++ runtime is its own
# (static, hidden), only GL/GLX/EGL/OSMesa names and dlsym are exported, and
# references to our own exports bind inside the library.
target_link_options(restyle_layer PRIVATE
  -static-libstdc++ -static-libgcc
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/librestyle.map
  -Wl,--exclude-libs,ALL
  -Wl,-Bsymbolic-functions
  -Wl,--no-undefined)
target_compile_options(restyle_layer PRIVATE -fno-semantic-interposition)
# dlsym runs before a sanitizer runtime is initialized (see dlsym.cpp).
set_source_files_properties(dlsym.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=all")
