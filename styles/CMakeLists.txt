add_library(restyle_styles STATIC loader.cpp names.cpp textures.cpp builtin.cpp)
target_include_directories(restyle_styles PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_styles PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# toml++ header-only: the preloaded layer links this library and must not
# bring a shared libtomlplusplus into the program's process.
get_target_property(RESTYLE_TOML_INCLUDES tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(restyle_styles SYSTEM PRIVATE ${RESTYLE_TOML_INCLUDES})
target_compile_definitions(restyle_styles PRIVATE TOML_HEADER_ONLY=1)
target_link_libraries(restyle_styles PUBLIC restyle_scene PRIVATE restyle_warnings)
