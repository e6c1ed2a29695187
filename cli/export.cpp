// restyle export: one captured frame written as a mesh (glTF, PLY, OBJ) or
// as vector art (SVG, PDF). The output's extension picks the writer; the
// dispatch is in runExport.
#include "cli/export.h"

#include <cstdio>

#include "export/mesh.h"
#include "scene/rsf.h"
#include "export/vector.h"
#include "styles/style.h"
#include "vk/restyler.h"

namespace restyle::cli {

namespace {

constexpr const char* kExportHelp = R"(
The output's extension picks the format:
  .glb   glTF 2.0, binary (one file)
  .gltf  glTF 2.0, JSON with the buffer embedded as a data: URI (one file)
  .ply   binary little-endian PLY: vertices with normals and colours, faces
         with the object they belong to (one mesh for the frame)
  .obj   Wavefront OBJ (an "o" per object, v/vn, colours as "v x y z r g b")
         and OUT.mtl beside it with the materials
  .svg   vector art in --style NAME (required): the style's feature lines
  .pdf   with their hidden parts removed, chained into polylines, over the
         surfaces as flat-shaded polygons sorted back to front, on the
         style's background; --size WxH (default: the program's window) in
         SVG pixels / PDF points (docs/vector-art.md)
Meshes are welded and indexed: a vertex is shared wherever its location
and every attribute written agree, so surfaces stay connected. Each object
(a run of batches under one modelview) is one mesh (glTF: and one node;
with --space object, the default, its vertices are in the object's own
space and its node carries the modelview, with --space eye they are in
eye space under identity nodes). PLY and OBJ have no transforms: they are
always in eye space. The glTF files also hold the frame's camera (GL's
eye space looks down -Z with +Y up, as glTF cameras do) and materials
from the captured fixed-function materials. `restyle ctl capture
OUT.glb` (or .gltf, .ply, .obj) writes the next frame of a running
program the same way.)";

}  // namespace

CLI::App* addExportCommand(CLI::App& app, ExportCommandOptions& o) {
  auto* cmd = app.add_subcommand("export", "Write a captured frame as a mesh (.glb .gltf .ply .obj) or vector art");
  cmd->footer(kExportHelp);
  cmd->add_option("file", o.input, "FILE.rsf")->required();
  cmd->add_option("-o,--output", o.output, "The file to write; its extension picks the format")->required();
  cmd->add_option("--frame", o.exp.frame, "Which frame of the file (from 0)");
  cmd->add_option("--space", o.space, "glTF: object (vertices in object space, nodes carry the modelview) or eye")
      ->check(CLI::IsMember({"eye", "object"}));
  cmd->add_option("--style", o.exp.style, "Vector art: the style whose lines and fills are drawn");
  cmd->add_option("--size", o.size, "Vector art: WxH in pixels (= points; default: the program's window)");
  cmd->add_option("--crease-deg", o.exp.crease_degrees, "Crease threshold in degrees (default 60)")
      ->check(CLI::Range(0.0, 180.0));
  return cmd;
}

int runExport(ExportCommandOptions& o) {
  o.exp.object_space = o.space == "object";
  const exporter::Format format = exporter::formatOf(o.output);
  if (format == exporter::Format::Unknown) {
    std::fprintf(stderr, "restyle: %s: unknown output format (known: %s)\n", o.output.c_str(),
                 exporter::knownExtensions());
    return 2;
  }
  std::vector<scene::Stream> frames;
  std::string error;
  if (!scene::loadCapture(o.input, frames, error)) {
    std::fprintf(stderr, "restyle: %s\n", error.c_str());
    return 2;
  }
  if (frames.empty()) {
    std::fprintf(stderr, "restyle: %s holds no frames\n", o.input.c_str());
    return 2;
  }
  if (o.exp.frame >= frames.size()) {
    std::fprintf(stderr, "restyle: --frame %llu: %s holds frames 0..%zu\n",
                 static_cast<unsigned long long>(o.exp.frame), o.input.c_str(), frames.size() - 1);
    return 2;
  }
  const scene::Stream& stream = frames[o.exp.frame];

  // The one place that picks the writer by format.
  if (exporter::isMeshFormat(format)) {
    exporter::MeshScene ms;
    if (!exporter::exportMesh(stream, o.exp, o.output, error, &ms)) {
      std::fprintf(stderr, "restyle: %s\n", error.c_str());
      return 1;
    }
    std::fprintf(stderr, "restyle: %s: frame %llu, %zu objects, %llu vertices, %llu triangles, %llu lines, %llu points\n",
                 o.output.c_str(), static_cast<unsigned long long>(stream.frame), ms.objects.size(),
                 static_cast<unsigned long long>(ms.vertices), static_cast<unsigned long long>(ms.triangles),
                 static_cast<unsigned long long>(ms.lines), static_cast<unsigned long long>(ms.points));
    return 0;
  }
  if (exporter::isVectorFormat(format)) {
    if (o.exp.style.empty()) {
      std::fprintf(stderr, "restyle: %s: vector art needs --style NAME\n", o.output.c_str());
      return 2;
    }
    exporter::VectorOptions vo;
    if (!o.size.empty() && !vk::parseImageSize(o.size, vo.width, vo.height)) {
      std::fprintf(stderr, "restyle: --size %s: expected WxH, each 1..16384\n", o.size.c_str());
      return 2;
    }
    const std::string path = styles::resolveStylePath(o.exp.style);
    styles::Style style;
    styles::LoadError le;
    if (path.empty()) {
      std::fprintf(stderr, "restyle: no style '%s' (restyle styles lists them)\n", o.exp.style.c_str());
      return 2;
    }
    if (!styles::loadStyle(path, {vk::builtinShaderDir()}, style, le)) {
      std::fprintf(stderr, "%s\n", le.str().c_str());
      return 2;
    }
    exporter::VectorStats stats;
    if (!exporter::exportVector(stream, style, vo, o.exp.crease_degrees, o.output, format, stats, error)) {
      std::fprintf(stderr, "restyle: %s\n", error.c_str());
      return 1;
    }
    std::fprintf(stderr, "restyle: %s: style %s, %llu polygons, %llu line segments (%llu visible runs of %llu edges), %.1f ms\n",
                 o.output.c_str(), style.name.c_str(), static_cast<unsigned long long>(stats.triangles),
                 static_cast<unsigned long long>(stats.segments), static_cast<unsigned long long>(stats.runs),
                 static_cast<unsigned long long>(stats.edges), stats.ms);
    return 0;
  }
  (void)stream;
  return 2;
}

}  // namespace restyle::cli
