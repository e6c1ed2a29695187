// What every export shares: the output format chosen by the file's
// extension, and the options of `restyle export` (meshes: mesh.h; vector
// art: vector.h).
#pragma once

#include <cstdint>
#include <string>

namespace restyle::exporter {

enum class Format { Unknown, Glb, Gltf, Ply, Obj, Svg, Pdf };

// The format of an output path from its extension, case-insensitive
// (.glb .gltf .ply .obj .svg .pdf); Unknown for any other.
Format formatOf(const std::string& path);
// "glb", "gltf", ... ("unknown" for Unknown).
const char* formatName(Format f);
// The extensions formatOf knows, for messages: ".glb, .gltf, ...".
const char* knownExtensions();
bool isMeshFormat(Format f);    // glb, gltf, ply, obj
bool isVectorFormat(Format f);  // svg, pdf

struct ExportOptions {
  uint64_t frame = 0;       // which frame of the capture
  // Meshes: object space (each object's vertices as the program sent them,
  // its node carrying the modelview) or eye space (every vertex through its
  // modelview, identity nodes). Object space is what a modelling package
  // expects: each object keeps its own pivot.
  bool object_space = true;
  std::string style;        // vector art: the style whose lines are drawn
  double crease_degrees = 60.0;
};

}  // namespace restyle::exporter
