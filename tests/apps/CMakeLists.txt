# GL test programs: small C11 programs, one per submission path, each
# writing its image as PPM to argv[1] and "glGetError <checkpoint>: 0x...."
# lines to stdout. They render through OSMesa (no display needed), except
# app_glx, which needs an X server (the e2e tests start Xvfb for it).
# Executables land in ${CMAKE_BINARY_DIR}/bin (CMAKE_RUNTIME_OUTPUT_DIRECTORY).

add_library(restyle_app_common STATIC common.c)
target_include_directories(restyle_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(restyle_app_common PUBLIC PkgConfig::OSMESA)
if(TARGET restyle_warnings)
  target_link_libraries(restyle_app_common PRIVATE restyle_warnings)
endif()

set(RESTYLE_OSMESA_APPS
  app_immediate
  app_lists
  app_arrays
  app_interleaved
  app_vbo
  app_twocontexts
  app_procaddress
  app_badinput
  app_fork_loop
  app_textured
)
foreach(app IN LISTS RESTYLE_OSMESA_APPS)
  add_executable(${app} ${app}.c)
  target_link_libraries(${app} PRIVATE restyle_app_common PkgConfig::OSMESA)
  if(TARGET restyle_warnings)
    target_link_libraries(${app} PRIVATE restyle_warnings)
  endif()
endforeach()
target_link_libraries(app_procaddress PRIVATE ${CMAKE_DL_LIBS})

# app_glx: libGL + GLX + Xlib; common.c is compiled again without OSMesa so
# that the process never loads libOSMesa next to libGL.
find_package(OpenGL REQUIRED COMPONENTS OpenGL GLX)
find_package(X11 REQUIRED)
add_executable(app_glx app_glx.c common.c)
target_compile_definitions(app_glx PRIVATE APP_NO_OSMESA)
target_include_directories(app_glx PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(app_glx PRIVATE OpenGL::GL OpenGL::GLX X11::X11)
if(TARGET restyle_warnings)
  target_link_libraries(app_glx PRIVATE restyle_warnings)
endif()

# The inplace present mode's test programs (tests/e2e/inplace_e2e_test.cpp):
# app_glx_loop reads its window back after the swap; app_inplace_state checks
# that the program's GL state survives, through OSMesa and (_glx) GLX.
add_executable(app_glx_loop app_glx_loop.c common.c)
add_executable(app_inplace_state_glx app_inplace_state.c common.c)
foreach(app app_glx_loop app_inplace_state_glx)
  target_compile_definitions(${app} PRIVATE APP_NO_OSMESA APP_GLX)
  target_include_directories(${app} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${app} PRIVATE OpenGL::GL OpenGL::GLX X11::X11)
endforeach()
add_executable(app_inplace_state app_inplace_state.c)
target_link_libraries(app_inplace_state PRIVATE restyle_app_common PkgConfig::OSMESA)
foreach(app app_glx_loop app_inplace_state_glx app_inplace_state)
  if(TARGET restyle_warnings)
    target_link_libraries(${app} PRIVATE restyle_warnings)
  endif()
endforeach()

# app_overlay: a GLX window the overlay tests move, resize and hide (tests/e2e/overlay_e2e_test.cpp).
add_executable(app_overlay app_overlay.c)
target_link_libraries(app_overlay PRIVATE OpenGL::GL OpenGL::GLX X11::X11)

# Every GL test program, for the e2e tests' dependencies.
set(RESTYLE_TEST_APPS ${RESTYLE_OSMESA_APPS} app_glx CACHE INTERNAL "GL test programs")

# The live-presenting edge cases (tests/e2e/live_e2e_test.cpp): app_spawn
# starts children (exec, spawn, fork) for --follow-children; app_multi has
# two windows drawn by two threads, a GLXWindow, and an exit that never
# destroys its context; app_dlclose dlopens and dlcloses libGL twice.
add_executable(app_spawn app_spawn.c)
target_link_libraries(app_spawn PRIVATE restyle_app_common PkgConfig::OSMESA)
add_executable(app_multi app_multi.c)
target_link_libraries(app_multi PRIVATE OpenGL::GL OpenGL::GLX X11::X11 Threads::Threads)
add_executable(app_dlclose app_dlclose.c)
target_link_libraries(app_dlclose PRIVATE X11::X11 ${CMAKE_DL_LIBS})
foreach(app app_spawn app_multi app_dlclose)
  if(TARGET restyle_warnings)
    target_link_libraries(${app} PRIVATE restyle_warnings)
  endif()
endforeach()

# app_skip_read: reads its framebuffer back on chosen frames, for the
# --skip-app-draws tests (tests/e2e/skip_e2e_test.cpp).
add_executable(app_skip_read app_skip_read.c)
target_link_libraries(app_skip_read PRIVATE OpenGL::GL OpenGL::GLX X11::X11)

# app_glsl: draws with a GLSL program, with the fixed-function pipeline, or
# both, for the tests of frames restyle cannot capture (tests/e2e/glsl_e2e_test.cpp).
add_executable(app_glsl app_glsl.c)
target_link_libraries(app_glsl PRIVATE OpenGL::GL OpenGL::GLX X11::X11 m)
# app_glsl_core: a 3.3 core-profile program (uniform block, element buffer,
# instanced base-vertex draws, primitive restart, its own transform feedback
# and a primitives query) for the same tests.
add_executable(app_glsl_core app_glsl_core.c)
target_link_libraries(app_glsl_core PRIVATE OpenGL::GL OpenGL::GLX X11::X11 m)
# app_gles: OpenGL ES 2 through EGL on X11 (client-memory indices), for the same tests.
add_executable(app_gles app_gles.c)
target_link_libraries(app_gles PRIVATE EGL GLESv2 X11::X11 m)
