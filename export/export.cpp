#include "export/export.h"

#include <algorithm>
#include <cctype>

namespace restyle::exporter {

Format formatOf(const std::string& path) {
  const auto dot = path.rfind('.');
  const auto slash = path.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return Format::Unknown;
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == "glb") return Format::Glb;
  if (ext == "gltf") return Format::Gltf;
  if (ext == "ply") return Format::Ply;
  if (ext == "obj") return Format::Obj;
  if (ext == "svg") return Format::Svg;
  if (ext == "pdf") return Format::Pdf;
  return Format::Unknown;
}

const char* formatName(Format f) {
  switch (f) {
    case Format::Glb: return "glb";
    case Format::Gltf: return "gltf";
    case Format::Ply: return "ply";
    case Format::Obj: return "obj";
    case Format::Svg: return "svg";
    case Format::Pdf: return "pdf";
    case Format::Unknown: break;
  }
  return "unknown";
}

const char* knownExtensions() { return ".glb, .gltf, .ply, .obj, .svg, .pdf"; }

bool isMeshFormat(Format f) { return f == Format::Glb || f == Format::Gltf || f == Format::Ply || f == Format::Obj; }
bool isVectorFormat(Format f) { return f == Format::Svg || f == Format::Pdf; }

}  // namespace restyle::exporter
