# End-to-end tests: the GL test programs (tests/apps/) and glxgears run
# natively, under the preloaded layer (passthrough) and under
# `restyle capture`; the .rsf files are checked with scene/ and against
# `restyle info --json`. Needs the layer (restyle_layer, build/lib/librestyle.so),
# the CLI (restyle, build/bin/restyle) and every app target.

# The environment of the test (RESTYLE_TEST_ENV, a list: A=1;B=2) is given
# to ctest as asked, but gtest_discover_tests (CMake 3.25) splits a list
# value of PROPERTIES, so ctest only sets its first entry (TIMEOUT goes first
# so that it survives). The test binary therefore also applies the whole
# list to every child it starts (RESTYLE_E2E_CHILD_ENV, entries joined by \n).
string(REPLACE ";" "\\n" RESTYLE_E2E_CHILD_ENV "${RESTYLE_TEST_ENV}")

# restyle_e2e_test(TARGET TIMEOUT SECONDS SOURCES ... [LIBS ...] [DEPENDS ...]):
# a gtest binary with process.cpp (binPath, cliPath, testEnvironment: the
# build's bin directory and the child environment above), the source tree on
# its include path and RESTYLE_SOURCE_DIR, discovered by ctest with that
# timeout and environment; DEPENDS: the programs it runs besides restyle and
# the layer.
function(restyle_e2e_test target)
  cmake_parse_arguments(E "" "TIMEOUT" "SOURCES;LIBS;DEPENDS" ${ARGN})
  add_executable(${target} ${E_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/process.cpp)
  target_link_libraries(${target} PRIVATE ${E_LIBS} GTest::gtest_main)
  if(TARGET restyle_warnings)
    target_link_libraries(${target} PRIVATE restyle_warnings)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
  gtest_discover_tests(${target} PROPERTIES TIMEOUT ${E_TIMEOUT} ENVIRONMENT "${RESTYLE_TEST_ENV}")
  add_dependencies(${target} restyle restyle_layer ${E_DEPENDS})
endfunction()

find_package(X11 REQUIRED)

restyle_e2e_test(restyle_e2e_tests TIMEOUT 180 SOURCES e2e_test.cpp
  LIBS restyle_scene nlohmann_json::nlohmann_json
  DEPENDS app_textured app_immediate app_lists app_arrays app_interleaved app_vbo app_twocontexts app_procaddress app_badinput app_glx)
target_compile_definitions(restyle_e2e_tests PRIVATE RESTYLE_LIB_DIR="${CMAKE_BINARY_DIR}/lib")

# The program's textures (textures_e2e_test.cpp): app_textured captured with
# --with-image, its textures' texels, versions and formats checked, and
# passthrough against the program's own image.
restyle_e2e_test(restyle_textures_e2e_tests TIMEOUT 120 SOURCES textures_e2e_test.cpp
  LIBS restyle_scene nlohmann_json::nlohmann_json DEPENDS app_textured)

# The drawing side of the CLI, end to end: `restyle run --present headless`
# on glxgears under Xvfb, `restyle demo` (every style, the contact sheet),
# passthrough fidelity against the demo's own OSMesa image, the listings
# (styles, devices) and the error reports (style file:line, GLSL
# shader:line, frame out of range, truncated captures). Reads the PNGs with
# restyle_vk and compares them with tests/vk/image_compare.cpp.
restyle_e2e_test(restyle_styles_e2e_tests TIMEOUT 60
  SOURCES styles_e2e_test.cpp ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp
  LIBS restyle_vk nlohmann_json::nlohmann_json
  DEPENDS restyle-demo app_immediate)

# Hot reload (view_e2e_test.cpp): `restyle view --out` on a copied toon
# style while its file, fragment shader and an include are edited, broken
# (GLSL, TOML, range, missing include: file:line once) and fixed; --orbit,
# --exit-after; the window form under Xvfb (XGetImage, XTest drag and key);
# `restyle run --present headless --watch` on the looping demo.
restyle_e2e_test(restyle_view_e2e_tests TIMEOUT 90
  SOURCES view_e2e_test.cpp ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp
  LIBS restyle_vk X11::X11 X11::Xtst
  DEPENDS restyle-demo)

# `restyle run --present inplace` (inplace_e2e_test.cpp): the styled image in
# restyle-demo's OSMesa buffer and in a GLX window under Xvfb (read back from
# the X server), compared with `restyle render` of a capture; the program's
# GL state and pending errors unchanged (app_inplace_state, OSMesa and GLX).
# Fault injection (fault_e2e_test.cpp): no device, a pipeline that fails, a
# failed render and the frame cap leave restyle-demo's PNG byte-identical.
restyle_e2e_test(restyle_inplace_e2e_tests TIMEOUT 120
  SOURCES inplace_e2e_test.cpp ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp
  LIBS restyle_vk
  DEPENDS restyle-demo app_glx_loop app_inplace_state app_inplace_state_glx)
# Inplace on OpenGL ES and core-profile contexts (inplace_shader_e2e_test.cpp):
# app_glsl_core, app_gles (also as a real ES 2.0 context) and es2gears_x11
# under Xvfb, their windows read back with XGetImage; the programs' output
# unchanged.
restyle_e2e_test(restyle_inplace_shader_e2e_tests TIMEOUT 120 SOURCES inplace_shader_e2e_test.cpp
  LIBS X11::X11
  DEPENDS app_glsl_core app_gles)
restyle_e2e_test(restyle_fault_e2e_tests TIMEOUT 120 SOURCES fault_e2e_test.cpp DEPENDS restyle-demo)

# The overlay present mode under Xvfb (overlay_e2e_test.cpp): the overlay
# window over app_overlay's as it moves, resizes and hides, read back with
# xwd; its keys through XTest; the fallback without a GLX window; pencil
# glxgears (the screenshot in docs/: RESTYLE_SCREENSHOT=PATH).
restyle_e2e_test(restyle_overlay_e2e_tests TIMEOUT 60 SOURCES overlay_e2e_test.cpp
  LIBS restyle_vk X11::X11 X11::Xtst X11::Xext
  DEPENDS app_overlay app_immediate app_glsl)

# `restyle ctl` and the layer's control socket, end to end: glxgears under
# Xvfb with `restyle run --present headless`, driven by `restyle ctl` and by
# raw requests on its socket (style switch, params, bad style files,
# malformed requests, socket modes, another user, capture, enable).
restyle_e2e_test(restyle_control_e2e_tests TIMEOUT 60 SOURCES control_e2e_test.cpp
  LIBS restyle_scene restyle_vk nlohmann_json::nlohmann_json
  DEPENDS app_fork_loop)

# Live presenting's edge cases (live_e2e_test.cpp): --follow-children
# (app_spawn: exec, spawn, fork without exec), two threads with two contexts
# and windows in the overlay, inplace and headless modes, a GLXWindow under
# the overlay, an exit without glXDestroyContext, dlclose of libGL
# (app_multi, app_dlclose under Xvfb, read back with XGetImage); ctl params
# kept across a hot reload (restyle-demo looping).
restyle_e2e_test(restyle_live_e2e_tests TIMEOUT 120 SOURCES live_e2e_test.cpp
  LIBS restyle_vk X11::X11 nlohmann_json::nlohmann_json
  DEPENDS restyle-demo app_spawn app_multi app_dlclose)

# --skip-app-draws (skip_e2e_test.cpp): app_skip_read under the overlay in
# Xvfb reads its back buffer every frame or at chosen frames and must see its
# own pixels and state; a program that never reads has its draws skipped
# (the stats' counters); inplace on restyle-demo shows the same image with
# and without skipping.
restyle_e2e_test(restyle_skip_e2e_tests TIMEOUT 90 SOURCES skip_e2e_test.cpp
  LIBS nlohmann_json::nlohmann_json
  DEPENDS restyle-demo app_skip_read)

# GLSL programs (glsl_e2e_test.cpp): app_glsl captured after its vertex
# stage (positions against a CPU reference, the same scene drawn the
# fixed-function way), and never blank with a program restyle does not
# capture: headless (images written, stats marked empty), inplace (the
# program's own pixels and errors), capture/info (the counts kept).
restyle_e2e_test(restyle_glsl_e2e_tests TIMEOUT 120 SOURCES glsl_e2e_test.cpp
  LIBS restyle_scene nlohmann_json::nlohmann_json
  DEPENDS app_glsl app_glsl_core app_gles)
