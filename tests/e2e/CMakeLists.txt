# End-to-end tests: the GL test programs (tests/apps/) and glxgears run
# natively, under the preloaded layer (passthrough) and under
# `restyle capture`; the .rsf files are checked with scene/ and against
# `restyle info --json`. Needs the layer (restyle_layer, build/lib/librestyle.so),
# the CLI (restyle, build/bin/restyle) and every app target.

add_executable(restyle_e2e_tests e2e_test.cpp process.cpp)
target_link_libraries(restyle_e2e_tests PRIVATE restyle_scene nlohmann_json::nlohmann_json GTest::gtest_main)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_e2e_tests PRIVATE restyle_warnings)
endif()
target_include_directories(restyle_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_e2e_tests PRIVATE
  RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RESTYLE_LIB_DIR="${CMAKE_BINARY_DIR}/lib")
# The environment of the test (RESTYLE_TEST_ENV, a list: A=1;B=2) is given
# to ctest as asked, but gtest_discover_tests (CMake 3.25) splits a list
# value of PROPERTIES, so ctest only sets its first entry (TIMEOUT goes first
# so that it survives). The test binary therefore also applies the whole
# list to every child it starts (RESTYLE_E2E_CHILD_ENV, entries joined by \n).
string(REPLACE ";" "\\n" RESTYLE_E2E_CHILD_ENV "${RESTYLE_TEST_ENV}")
target_compile_definitions(restyle_e2e_tests PRIVATE RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
gtest_discover_tests(restyle_e2e_tests PROPERTIES TIMEOUT 180 ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_dependencies(restyle_e2e_tests restyle restyle_layer
  app_immediate app_lists app_arrays app_interleaved app_vbo app_twocontexts app_procaddress app_badinput app_glx)

# The drawing side of the CLI, end to end: `restyle run --present headless`
# on glxgears under Xvfb, `restyle demo` (every style, the contact sheet),
# passthrough fidelity against the demo's own OSMesa image, the listings
# (styles, devices) and the error reports (style file:line, GLSL
# shader:line, frame out of range, truncated captures). Reads the PNGs with
# restyle_vk and compares them with tests/vk/image_compare.cpp.
add_executable(restyle_styles_e2e_tests styles_e2e_test.cpp process.cpp ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp)
target_link_libraries(restyle_styles_e2e_tests PRIVATE restyle_vk nlohmann_json::nlohmann_json GTest::gtest_main)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_styles_e2e_tests PRIVATE restyle_warnings)
endif()
target_include_directories(restyle_styles_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_styles_e2e_tests PRIVATE
  RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
gtest_discover_tests(restyle_styles_e2e_tests PROPERTIES TIMEOUT 60 ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_dependencies(restyle_styles_e2e_tests restyle restyle_layer restyle-demo app_immediate)

# Hot reload (view_e2e_test.cpp): `restyle view --out` on a copied toon
# style while its file, fragment shader and an include are edited, broken
# (GLSL, TOML, range, missing include: file:line once) and fixed; --orbit,
# --exit-after; the window form under Xvfb (XGetImage, XTest drag and key);
# `restyle run --present headless --watch` on the looping demo.
add_executable(restyle_view_e2e_tests view_e2e_test.cpp process.cpp ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp)
find_package(X11 REQUIRED)
target_link_libraries(restyle_view_e2e_tests PRIVATE restyle_vk X11::X11 X11::Xtst GTest::gtest_main)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_view_e2e_tests PRIVATE restyle_warnings)
endif()
target_include_directories(restyle_view_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_view_e2e_tests PRIVATE
  RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RESTYLE_SOURCE_TREE="${CMAKE_SOURCE_DIR}"
  RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
gtest_discover_tests(restyle_view_e2e_tests PROPERTIES TIMEOUT 90 ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_dependencies(restyle_view_e2e_tests restyle restyle_layer restyle-demo)

# `restyle run --present inplace` (inplace_e2e_test.cpp): the styled image in
# restyle-demo's OSMesa buffer and in a GLX window under Xvfb (read back from
# the X server), compared with `restyle render` of a capture; the program's
# GL state and pending errors unchanged (app_inplace_state, OSMesa and GLX).
# Fault injection (fault_e2e_test.cpp): no device, a pipeline that fails, a
# failed render and the frame cap leave restyle-demo's PNG byte-identical.
add_executable(restyle_inplace_e2e_tests inplace_e2e_test.cpp process.cpp ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp)
add_executable(restyle_fault_e2e_tests fault_e2e_test.cpp process.cpp)
target_link_libraries(restyle_inplace_e2e_tests PRIVATE restyle_vk GTest::gtest_main)
target_link_libraries(restyle_fault_e2e_tests PRIVATE GTest::gtest_main)
foreach(t restyle_inplace_e2e_tests restyle_fault_e2e_tests)
  if(TARGET restyle_warnings)
    target_link_libraries(${t} PRIVATE restyle_warnings)
  endif()
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${t} PRIVATE
    RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
  gtest_discover_tests(${t} PROPERTIES TIMEOUT 120 ENVIRONMENT "${RESTYLE_TEST_ENV}")
  add_dependencies(${t} restyle restyle_layer restyle-demo)
endforeach()
add_dependencies(restyle_inplace_e2e_tests app_glx_loop app_inplace_state app_inplace_state_glx)

# The overlay present mode under Xvfb (overlay_e2e_test.cpp): the overlay
# window over app_overlay's as it moves, resizes and hides, read back with
# xwd; its keys through XTest; the fallback without a GLX window; pencil
# glxgears (the screenshot in docs/: RESTYLE_SCREENSHOT=PATH).
find_package(X11 REQUIRED)
add_executable(restyle_overlay_e2e_tests overlay_e2e_test.cpp process.cpp)
target_link_libraries(restyle_overlay_e2e_tests PRIVATE restyle_vk X11::X11 X11::Xtst X11::Xext GTest::gtest_main)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_overlay_e2e_tests PRIVATE restyle_warnings)
endif()
target_include_directories(restyle_overlay_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_overlay_e2e_tests PRIVATE
  RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
gtest_discover_tests(restyle_overlay_e2e_tests PROPERTIES TIMEOUT 60 ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_dependencies(restyle_overlay_e2e_tests restyle restyle_layer app_overlay app_immediate)

# `restyle ctl` and the layer's control socket, end to end: glxgears under
# Xvfb with `restyle run --present headless`, driven by `restyle ctl` and by
# raw requests on its socket (style switch, params, bad style files,
# malformed requests, socket modes, another user, capture, enable).
add_executable(restyle_control_e2e_tests control_e2e_test.cpp process.cpp)
target_link_libraries(restyle_control_e2e_tests PRIVATE restyle_scene restyle_vk nlohmann_json::nlohmann_json GTest::gtest_main)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_control_e2e_tests PRIVATE restyle_warnings)
endif()
target_include_directories(restyle_control_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_control_e2e_tests PRIVATE
  RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
gtest_discover_tests(restyle_control_e2e_tests PROPERTIES TIMEOUT 60 ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_dependencies(restyle_control_e2e_tests restyle restyle_layer app_fork_loop)

# Live presenting's edge cases (live_e2e_test.cpp): --follow-children
# (app_spawn: exec, spawn, fork without exec), two threads with two contexts
# and windows in the overlay, inplace and headless modes, a GLXWindow under
# the overlay, an exit without glXDestroyContext, dlclose of libGL
# (app_multi, app_dlclose under Xvfb, read back with XGetImage); ctl params
# kept across a hot reload (restyle-demo looping).
add_executable(restyle_live_e2e_tests live_e2e_test.cpp process.cpp)
target_link_libraries(restyle_live_e2e_tests PRIVATE restyle_vk X11::X11 nlohmann_json::nlohmann_json GTest::gtest_main)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_live_e2e_tests PRIVATE restyle_warnings)
endif()
target_include_directories(restyle_live_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_live_e2e_tests PRIVATE
  RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
gtest_discover_tests(restyle_live_e2e_tests PROPERTIES TIMEOUT 120 ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_dependencies(restyle_live_e2e_tests restyle restyle_layer restyle-demo app_spawn app_multi app_dlclose)

# --skip-app-draws (skip_e2e_test.cpp): app_skip_read under the overlay in
# Xvfb reads its back buffer every frame or at chosen frames and must see its
# own pixels and state; a program that never reads has its draws skipped
# (the stats' counters); inplace on restyle-demo shows the same image with
# and without skipping.
add_executable(restyle_skip_e2e_tests skip_e2e_test.cpp process.cpp)
target_link_libraries(restyle_skip_e2e_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_skip_e2e_tests PRIVATE restyle_warnings)
endif()
target_include_directories(restyle_skip_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_skip_e2e_tests PRIVATE
  RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RESTYLE_E2E_CHILD_ENV="${RESTYLE_E2E_CHILD_ENV}")
gtest_discover_tests(restyle_skip_e2e_tests PROPERTIES TIMEOUT 90 ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_dependencies(restyle_skip_e2e_tests restyle restyle_layer restyle-demo app_skip_read)
