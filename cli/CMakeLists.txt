add_executable(restyle main.cpp ctl.cpp export.cpp render.cpp sheet.cpp view.cpp)
target_link_libraries(restyle PRIVATE restyle_scene restyle_export restyle_info restyle_styles restyle_vk restyle_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
# restyle view's window: xcb, with a Vulkan swapchain (vk/swapchain.h).
pkg_check_modules(RESTYLE_CLI_XCB REQUIRED IMPORTED_TARGET xcb)
target_link_libraries(restyle PRIVATE PkgConfig::RESTYLE_CLI_XCB)
