add_library(restyle_scene STATIC stream.cpp rsf.cpp weld.cpp build.cpp gpu.cpp)
target_include_directories(restyle_scene PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(restyle_scene PRIVATE restyle_warnings)
