add_library(restyle_vk STATIC compiler.cpp context.cpp resources.cpp target.cpp textures.cpp program_textures.cpp pipeline.cpp renderer.cpp restyler.cpp png.cpp watch.cpp swapchain.cpp)
target_include_directories(restyle_vk PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(restyle_vk PUBLIC restyle_scene restyle_styles Vulkan::Vulkan
  PRIVATE restyle_warnings glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits)
# Debian builds glslang without RTTI: UBSan's vptr check needs typeinfo for
# TShader/TProgram, which does not exist, so the sanitized link fails. Only
# compiler.cpp includes glslang; only it drops that one check.
if(RESTYLE_SANITIZE)
  set_source_files_properties(compiler.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
target_compile_definitions(restyle_vk PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(restyle_vk PRIVATE PkgConfig::STB)
