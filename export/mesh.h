// A captured frame as connected meshes: the Frame's objects with welded,
// indexed vertices, normals, colours, materials from the fixed-function
// state, their modelviews and the frame's camera (HijackGL §4.5, the
// geometry-capture module), and writers for glTF 2.0 (.glb, .gltf), PLY
// and OBJ (+ .mtl).
//
// buildMeshScene() does the work once for every format: each writer only
// lays the MeshScene out in its file. A test can check the MeshScene
// against the Frame and the file read back against the MeshScene.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "export/export.h"
#include "scene/stream.h"

namespace restyle::exporter {

// A fixed-function material in glTF's metallic-roughness terms (see
// mesh.cpp for the mapping). unlit: drawn without lighting (GL_LIGHTING
// off): the colour is the vertex colour alone (KHR_materials_unlit).
struct MeshMaterial {
  std::array<float, 4> base_color{1, 1, 1, 1};
  std::array<float, 3> emissive{0, 0, 0};
  std::array<float, 3> specular{0, 0, 0};  // GL's specular colour, kept for OBJ's Ks and KHR_materials_specular
  float shininess = 0;                     // GL's, 0..128, kept for OBJ's Ns
  float metallic = 0, roughness = 1;
  bool unlit = false;
  bool double_sided = true;  // GL draws both sides unless GL_CULL_FACE is on
  bool blend = false;
  bool operator==(const MeshMaterial&) const = default;
};

enum class MeshMode : uint8_t { Points = 0, Lines = 1, Triangles = 2 };

// One primitive of an object: its own welded vertices and the indices into
// them (1, 2 or 3 per point, segment, triangle). normals and colors are
// either empty or one per position.
struct MeshPart {
  MeshMode mode = MeshMode::Triangles;
  uint32_t material = 0;  // into MeshScene::materials
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<float, 3>> normals;  // unit length
  std::vector<std::array<float, 4>> colors;   // RGBA in [0, 1]
  std::vector<uint32_t> indices;
};

// One Frame object (a run of batches under one modelview).
struct MeshObject {
  std::string name;                // "object-N-ID" (N: index in the Frame, ID: its stable id in hex)
  uint64_t id = 0;                 // Frame::objects[].id
  uint32_t frame_object = 0;       // index into Frame::objects
  std::array<float, 16> matrix{};  // node matrix, column-major: the modelview (object space) or identity (eye space)
  std::vector<MeshPart> parts;     // triangles per material, then lines, then points
};

// The camera of the frame, from the projection of most of its triangles
// (its node is the identity: glTF's camera space is GL's eye space).
struct MeshCamera {
  bool perspective = true;
  float yfov = 0, aspect = 0, znear = 0, zfar = 0;  // perspective; zfar 0: infinite
  float xmag = 0, ymag = 0;                         // orthographic (znear, zfar too)
  bool off_center = false;                          // the frustum was asymmetric: glTF cannot say so
};

struct MeshScene {
  std::vector<MeshMaterial> materials;
  std::vector<MeshObject> objects;
  std::optional<MeshCamera> camera;
  // Counts over all objects, for messages and tests.
  uint64_t vertices = 0, triangles = 0, lines = 0, points = 0;
};

// Rebuilds the stream as a Frame and turns it into a MeshScene. Triangles
// flagged degenerate (fewer than three distinct welded locations) are left
// out, as every mesh tool would drop them. Vertices of one part are shared
// where the welded location and every attribute written (normal, colour)
// agree; normals are the program's where it sent them, else the smooth
// normals split at creases (options.crease_degrees). Returns false with a
// reason when the stream is invalid.
bool buildMeshScene(const scene::Stream& stream, const ExportOptions& options, MeshScene& out, std::string& error);

// Writers: each writes PATH (through PATH.tmp.PID, renamed when complete)
// and returns false with a one-line reason naming the file.
bool writeGltf(const MeshScene& scene, const std::string& path, bool binary, std::string& error);
bool writePly(const MeshScene& scene, const std::string& path, std::string& error);
// Writes PATH and, beside it, PATH with the extension .mtl.
bool writeObj(const MeshScene& scene, const std::string& path, std::string& error);

// buildMeshScene, then the writer of formatOf(path) (a mesh format).
bool exportMesh(const scene::Stream& stream, const ExportOptions& options, const std::string& path,
                std::string& error, MeshScene* built = nullptr);

}  // namespace restyle::exporter
