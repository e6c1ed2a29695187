// PLY (http://paulbourke.net/dataformats/ply/), binary little endian: one
// mesh for the frame, in eye space (PLY has no transforms). Vertices carry
// x y z, nx ny nz and red green blue alpha (uchar; the vertex colour
// times the material's base colour, so the file looks as the frame did
// without the material); faces carry their vertex_indices and the object
// they belong to (object_id: the index of the object in the file, in
// the order of the object list in the comments); the program's lines are
// an edge element (vertex1 vertex2 object_id), as rply and meshlab read
// it. Vertices are shared within an object where position, normal and
// colour agree, across its materials too.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>

#include "export/file.h"
#include "export/mesh.h"

namespace restyle::exporter {

namespace {

struct PlyVertex {
  float p[3], n[3];
  uint8_t c[4];
};
static_assert(sizeof(PlyVertex) == 28);

uint8_t toByte(float v) { return uint8_t(std::lround(std::min(1.0f, std::max(0.0f, v)) * 255.0f)); }

template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // x86 and arm64 Linux are little endian, as the header says
  out.append(b, sizeof(T));
}

}  // namespace

bool writePly(const MeshScene& ms, const std::string& path, std::string& error) {
  std::vector<PlyVertex> vertices;
  std::vector<std::array<int32_t, 4>> faces;  // a, b, c, object
  std::vector<std::array<int32_t, 3>> edges;  // a, b, object
  for (size_t o = 0; o < ms.objects.size(); ++o) {
    std::unordered_map<std::string, int32_t> shared;
    for (const MeshPart& part : ms.objects[o].parts) {
      const MeshMaterial& mat = ms.materials[part.material];
      std::vector<int32_t> index_of(part.positions.size());
      for (size_t v = 0; v < part.positions.size(); ++v) {
        PlyVertex pv{};
        std::memcpy(pv.p, part.positions[v].data(), sizeof pv.p);
        if (!part.normals.empty()) std::memcpy(pv.n, part.normals[v].data(), sizeof pv.n);
        for (int i = 0; i < 4; ++i) pv.c[i] = toByte((part.colors.empty() ? 1.0f : part.colors[v][i]) * mat.base_color[i]);
        auto [it, inserted] =
            shared.try_emplace(std::string(reinterpret_cast<const char*>(&pv), sizeof pv), int32_t(vertices.size()));
        if (inserted) vertices.push_back(pv);
        index_of[v] = it->second;
      }
      const auto& ix = part.indices;
      if (part.mode == MeshMode::Triangles)
        for (size_t i = 0; i + 2 < ix.size(); i += 3)
          faces.push_back({index_of[ix[i]], index_of[ix[i + 1]], index_of[ix[i + 2]], int32_t(o)});
      else if (part.mode == MeshMode::Lines)
        for (size_t i = 0; i + 1 < ix.size(); i += 2) edges.push_back({index_of[ix[i]], index_of[ix[i + 1]], int32_t(o)});
    }
  }
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment restyle export: one captured frame, eye space\n";
  for (size_t o = 0; o < ms.objects.size(); ++o)
    out += "comment object " + std::to_string(o) + " " + ms.objects[o].name + "\n";
  out += "element vertex " + std::to_string(vertices.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "property float nx\nproperty float ny\nproperty float nz\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  out += "element face " + std::to_string(faces.size()) +
         "\nproperty list uchar int vertex_indices\nproperty int object_id\n";
  if (!edges.empty())
    out += "element edge " + std::to_string(edges.size()) +
           "\nproperty int vertex1\nproperty int vertex2\nproperty int object_id\n";
  out += "end_header\n";
  out.reserve(out.size() + vertices.size() * sizeof(PlyVertex) + faces.size() * 17 + edges.size() * 12);
  out.append(reinterpret_cast<const char*>(vertices.data()), vertices.size() * sizeof(PlyVertex));
  for (const auto& f : faces) {
    put<uint8_t>(out, 3);
    for (int32_t v : f) put(out, v);
  }
  for (const auto& e : edges)
    for (int32_t v : e) put(out, v);
  return writeFileAtomic(path, out, error);
}

}  // namespace restyle::exporter
