// glTF 2.0 (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html),
// binary .glb or JSON .gltf with its buffer embedded as a base64 data: URI
// (one self-contained file, as Blender, three.js and assimp read it),
// serialized by Debian's tinygltf (libtinygltf: its implementation is
// compiled in the shared library, so no TINYGLTF_IMPLEMENTATION here).
//
// Layout: one buffer; per accessor one tightly packed bufferView (no
// byteStride needed), each starting on a 4-byte boundary; POSITION with
// min/max (required), NORMAL, COLOR_0 as float VEC3/VEC3/VEC4, indices
// as UNSIGNED_INT SCALAR. One mesh and one node per object, a camera node.
#include <tiny_gltf.h>

#include <cstring>
#include <sstream>

#include "export/file.h"
#include "export/mesh.h"

namespace restyle::exporter {

namespace {

constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// Appends bytes as a new bufferView (4-byte aligned) and returns its index.
int addView(tinygltf::Model& m, const void* data, size_t bytes, int target) {
  std::vector<unsigned char>& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = buf.size();
  v.byteLength = bytes;
  v.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  m.bufferViews.push_back(v);
  return int(m.bufferViews.size() - 1);
}

template <size_t N>
int addFloatAccessor(tinygltf::Model& m, const std::vector<std::array<float, N>>& values, bool min_max) {
  tinygltf::Accessor a;
  a.bufferView = addView(m, values.data(), values.size() * sizeof(values[0]), kArrayBuffer);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = values.size();
  a.type = N == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
  if (min_max && !values.empty()) {
    a.minValues.assign(N, 0);
    a.maxValues.assign(N, 0);
    for (size_t i = 0; i < N; ++i) a.minValues[i] = a.maxValues[i] = values[0][i];
    for (const auto& v : values)
      for (size_t i = 0; i < N; ++i) {
        a.minValues[i] = std::min(a.minValues[i], double(v[i]));
        a.maxValues[i] = std::max(a.maxValues[i], double(v[i]));
      }
  }
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

int addIndexAccessor(tinygltf::Model& m, const std::vector<uint32_t>& indices) {
  tinygltf::Accessor a;
  a.bufferView = addView(m, indices.data(), indices.size() * sizeof(uint32_t), kElementArrayBuffer);
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.count = indices.size();
  a.type = TINYGLTF_TYPE_SCALAR;
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

bool isIdentity(const std::array<float, 16>& m) {
  for (int i = 0; i < 16; ++i)
    if (m[i] != (i % 5 == 0 ? 1.0f : 0.0f)) return false;
  return true;
}

}  // namespace

bool writeGltf(const MeshScene& ms, const std::string& path, bool binary, std::string& error) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "restyle export";
  m.buffers.resize(1);
  bool unlit_used = false;
  for (size_t i = 0; i < ms.materials.size(); ++i) {
    const MeshMaterial& mm = ms.materials[i];
    tinygltf::Material mat;
    mat.name = "material-" + std::to_string(i);
    mat.pbrMetallicRoughness.baseColorFactor.assign(mm.base_color.begin(), mm.base_color.end());
    mat.pbrMetallicRoughness.metallicFactor = mm.metallic;
    mat.pbrMetallicRoughness.roughnessFactor = mm.roughness;
    mat.emissiveFactor.assign(mm.emissive.begin(), mm.emissive.end());
    mat.doubleSided = mm.double_sided;
    mat.alphaMode = mm.blend ? "BLEND" : "OPAQUE";
    if (mm.unlit) {
      mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
      unlit_used = true;
    }
    m.materials.push_back(mat);
  }
  if (unlit_used) m.extensionsUsed.push_back("KHR_materials_unlit");

  tinygltf::Scene scene;
  scene.name = "frame";
  for (const MeshObject& mo : ms.objects) {
    tinygltf::Mesh mesh;
    mesh.name = mo.name;
    for (const MeshPart& part : mo.parts) {
      tinygltf::Primitive p;
      p.mode = part.mode == MeshMode::Triangles ? TINYGLTF_MODE_TRIANGLES
               : part.mode == MeshMode::Lines   ? TINYGLTF_MODE_LINE
                                                : TINYGLTF_MODE_POINTS;
      p.material = int(part.material);
      p.attributes["POSITION"] = addFloatAccessor(m, part.positions, true);
      if (!part.normals.empty()) p.attributes["NORMAL"] = addFloatAccessor(m, part.normals, false);
      if (!part.colors.empty()) p.attributes["COLOR_0"] = addFloatAccessor(m, part.colors, false);
      p.indices = addIndexAccessor(m, part.indices);
      mesh.primitives.push_back(p);
    }
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = mo.name;
    node.mesh = int(m.meshes.size() - 1);
    if (!isIdentity(mo.matrix)) node.matrix.assign(mo.matrix.begin(), mo.matrix.end());
    m.nodes.push_back(node);
    scene.nodes.push_back(int(m.nodes.size() - 1));
  }
  if (ms.camera) {
    const MeshCamera& c = *ms.camera;
    tinygltf::Camera cam;
    cam.name = "camera";
    if (c.perspective) {
      cam.type = "perspective";
      cam.perspective.yfov = c.yfov;
      cam.perspective.aspectRatio = c.aspect;
      cam.perspective.znear = c.znear;
      cam.perspective.zfar = c.zfar;  // 0: not written, an infinite projection
    } else {
      cam.type = "orthographic";
      cam.orthographic.xmag = c.xmag;
      cam.orthographic.ymag = c.ymag;
      cam.orthographic.znear = c.znear;
      cam.orthographic.zfar = c.zfar;
    }
    m.cameras.push_back(cam);
    // GL's eye space is the camera's space, and the object nodes map into
    // eye space: the camera sits at the root with no transform.
    tinygltf::Node node;
    node.name = "camera";
    node.camera = 0;
    m.nodes.push_back(node);
    scene.nodes.push_back(int(m.nodes.size() - 1));
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  // The GLB binary chunk and the buffer's byteLength agree when the buffer
  // is a multiple of 4 bytes long.
  while (m.buffers[0].data.size() % 4) m.buffers[0].data.push_back(0);
  if (m.buffers[0].data.empty()) m.buffers.clear();

  tinygltf::TinyGLTF writer;
  std::ostringstream os;
  if (!writer.WriteGltfSceneToStream(&m, os, !binary, binary)) {
    error = path + ": the glTF writer failed";
    return false;
  }
  return writeFileAtomic(path, os.str(), error);
}

}  // namespace restyle::exporter
