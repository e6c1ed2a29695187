# Exports of a captured frame: meshes (glTF, PLY, OBJ) and vector art.
find_package(TinyGLTF CONFIG REQUIRED)

# The mesh writers on their own: the layer links them for `restyle ctl
# capture FILE.glb` without pulling cairo into the program.
add_library(restyle_export_mesh STATIC
  export.cpp
  file.cpp
  mesh.cpp
  gltf.cpp
  ply.cpp
  obj.cpp
)
target_link_libraries(restyle_export_mesh PUBLIC restyle_scene PRIVATE TinyGLTF::TinyGLTF restyle_warnings)

add_library(restyle_export STATIC
  vector.cpp
  hidden_lines.cpp
)
target_link_libraries(restyle_export PUBLIC restyle_export_mesh restyle_scene PRIVATE restyle_warnings)
# Vector art (vector.cpp): cairo's SVG and PDF surfaces.
pkg_check_modules(RESTYLE_CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(restyle_export PUBLIC restyle_styles PRIVATE PkgConfig::RESTYLE_CAIRO)
