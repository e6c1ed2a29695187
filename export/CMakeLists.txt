# Exports of a captured frame: meshes (glTF, PLY, OBJ) and vector art.
find_package(TinyGLTF CONFIG REQUIRED)

add_library(restyle_export STATIC
  export.cpp
  file.cpp
  mesh.cpp
  gltf.cpp
  ply.cpp
  obj.cpp
  vector.cpp
  hidden_lines.cpp
)
target_link_libraries(restyle_export PUBLIC restyle_scene PRIVATE TinyGLTF::TinyGLTF restyle_warnings)
# Vector art (vector.cpp): cairo's SVG and PDF surfaces.
pkg_check_modules(RESTYLE_CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(restyle_export PUBLIC restyle_styles PRIVATE PkgConfig::RESTYLE_CAIRO)
