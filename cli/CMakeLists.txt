add_executable(restyle main.cpp render.cpp sheet.cpp view.cpp)
target_link_libraries(restyle PRIVATE restyle_scene restyle_info restyle_styles restyle_vk restyle_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
