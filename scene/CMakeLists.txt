add_library(restyle_scene STATIC stream.cpp rsf.cpp rsf_textures.cpp rsf_chunks.cpp rsf_image.cpp image_error.cpp weld.cpp frame.cpp objects.cpp edges.cpp build.cpp assemble.cpp view.cpp
            cache.cpp gpu.cpp)
target_include_directories(restyle_scene PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(restyle_scene PRIVATE restyle_warnings PUBLIC Threads::Threads)
# A frame described as JSON (restyle info --json, the headless presenter's --stats).
add_library(restyle_info STATIC info.cpp)
target_link_libraries(restyle_info PUBLIC restyle_scene nlohmann_json::nlohmann_json PRIVATE restyle_warnings)
