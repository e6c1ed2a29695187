add_library(restyle_styles STATIC loader.cpp names.cpp textures.cpp builtin.cpp)
target_include_directories(restyle_styles PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(restyle_styles PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(restyle_styles PUBLIC restyle_scene PRIVATE restyle_warnings tomlplusplus::tomlplusplus)
