# restyle-demo: the bundled demo program (a GL 1.x scene through OSMesa,
# written as PNG with stb_image_write). `restyle demo` runs it under the layer.
add_executable(restyle-demo restyle_demo.c)
target_link_libraries(restyle-demo PRIVATE PkgConfig::OSMESA PkgConfig::STB m)
if(TARGET restyle_warnings)
  target_link_libraries(restyle-demo PRIVATE restyle_warnings)
endif()
