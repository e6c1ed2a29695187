// Wavefront OBJ with its .mtl, in eye space (OBJ has no transforms): an
// "o" per object, positions "v x y z r g b" (the colour extension that
// meshlab, Blender and assimp read; written when the object's parts carry
// vertex colours), "vn" normals, faces "f v//vn" indexed from 1 and
// shared within an object wherever position (and colour) agree, so a
// normal split at a crease keeps the surface connected; the program's
// lines as "l", points as "p"; "usemtl" per part. The .mtl maps the
// material back to Phong terms: Kd the base colour, Ks/Ns GL's specular
// colour and shininess (scaled to OBJ's 0..1000), Ke the emission, d the
// alpha, illum 0 for unlit materials, 2 otherwise.
#include <algorithm>
#include <cinttypes>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unordered_map>

#include "export/file.h"
#include "export/mesh.h"

namespace restyle::exporter {

namespace {

void appendf(std::string& out, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
void appendf(std::string& out, const char* fmt, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (n > 0) out.append(buf, std::min<size_t>(size_t(n), sizeof buf - 1));
}

}  // namespace

bool writeObj(const MeshScene& ms, const std::string& path, std::string& error) {
  namespace fs = std::filesystem;
  const fs::path mtl_path = fs::path(path).replace_extension(".mtl");
  std::string mtl = "# restyle export: materials of one captured frame\n";
  for (size_t i = 0; i < ms.materials.size(); ++i) {
    const MeshMaterial& m = ms.materials[i];
    appendf(mtl, "\nnewmtl material-%zu\n", i);
    appendf(mtl, "Kd %.6g %.6g %.6g\n", m.base_color[0], m.base_color[1], m.base_color[2]);
    appendf(mtl, "Ks %.6g %.6g %.6g\n", m.specular[0], m.specular[1], m.specular[2]);
    appendf(mtl, "Ke %.6g %.6g %.6g\n", m.emissive[0], m.emissive[1], m.emissive[2]);
    appendf(mtl, "Ns %.6g\nd %.6g\nillum %d\n", m.shininess * (1000.0 / 128.0), m.base_color[3], m.unlit ? 0 : 2);
  }
  std::string out = "# restyle export: one captured frame, eye space\n";
  appendf(out, "mtllib %s\n", mtl_path.filename().c_str());
  uint64_t v_base = 1, n_base = 1;
  for (const MeshObject& mo : ms.objects) {
    appendf(out, "o %s\n", mo.name.c_str());
    bool colors = false;
    for (const MeshPart& p : mo.parts) colors = colors || !p.colors.empty();
    std::unordered_map<std::string, uint64_t> v_ids, n_ids;
    std::vector<std::vector<uint64_t>> v_of(mo.parts.size()), n_of(mo.parts.size());
    for (size_t pi = 0; pi < mo.parts.size(); ++pi) {
      const MeshPart& p = mo.parts[pi];
      for (size_t v = 0; v < p.positions.size(); ++v) {
        float key[7] = {p.positions[v][0], p.positions[v][1], p.positions[v][2], 1, 1, 1, 0};
        if (!p.colors.empty()) std::memcpy(key + 3, p.colors[v].data(), 3 * sizeof(float));
        auto [it, inserted] = v_ids.try_emplace(std::string(reinterpret_cast<const char*>(key), sizeof key), v_base);
        if (inserted) {
          if (colors)
            appendf(out, "v %.9g %.9g %.9g %.6g %.6g %.6g\n", key[0], key[1], key[2], key[3], key[4], key[5]);
          else
            appendf(out, "v %.9g %.9g %.9g\n", key[0], key[1], key[2]);
          ++v_base;
        }
        v_of[pi].push_back(it->second);
        if (p.normals.empty()) continue;
        auto [nt, n_new] =
            n_ids.try_emplace(std::string(reinterpret_cast<const char*>(p.normals[v].data()), 12), n_base);
        if (n_new) {
          appendf(out, "vn %.7g %.7g %.7g\n", p.normals[v][0], p.normals[v][1], p.normals[v][2]);
          ++n_base;
        }
        n_of[pi].push_back(nt->second);
      }
    }
    for (size_t pi = 0; pi < mo.parts.size(); ++pi) {
      const MeshPart& p = mo.parts[pi];
      appendf(out, "usemtl material-%u\n", p.material);
      const auto& ix = p.indices;
      if (p.mode == MeshMode::Triangles) {
        for (size_t i = 0; i + 2 < ix.size(); i += 3) {
          out += "f";
          for (int k = 0; k < 3; ++k)
            if (p.normals.empty()) appendf(out, " %" PRIu64, v_of[pi][ix[i + k]]);
            else appendf(out, " %" PRIu64 "//%" PRIu64, v_of[pi][ix[i + k]], n_of[pi][ix[i + k]]);
          out += "\n";
        }
      } else if (p.mode == MeshMode::Lines) {
        for (size_t i = 0; i + 1 < ix.size(); i += 2)
          appendf(out, "l %" PRIu64 " %" PRIu64 "\n", v_of[pi][ix[i]], v_of[pi][ix[i + 1]]);
      } else {
        for (uint32_t i : ix) appendf(out, "p %" PRIu64 "\n", v_of[pi][i]);
      }
    }
  }
  if (!writeFileAtomic(mtl_path.string(), mtl, error)) return false;
  return writeFileAtomic(path, out, error);
}

}  // namespace restyle::exporter
