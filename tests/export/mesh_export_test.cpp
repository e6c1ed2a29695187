// Mesh exports (export/mesh.h) read back: the golden captures (the demo
// frame and glxgears) and hand-built closed meshes (a torus, genus 1, and a
// sphere, genus 0) written as .glb, .gltf, .ply and .obj, loaded with
// tinygltf and with assimp (an independent reader), their vertex, face and
// object counts compared with the Frame, the genus of closed components
// compared with the Frame's, the placement of the objects checked in eye
// space, and the glTF files checked against the spec (mesh_check.h).
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "export/mesh.h"
#include "scene/frame.h"
#include "scene/rsf.h"
#include "tests/export/mesh_check.h"
#include "tests/unit/frame_testing.h"

namespace {

namespace fs = std::filesystem;
using namespace restyle;
using exporter::testing::Component;
using exporter::testing::components;
using exporter::testing::validateGltfFile;
using exporter::testing::weldExact;
using scene::testing::operator*;

const char* const kFormats[] = {"glb", "gltf", "ply", "obj"};

fs::path tempDir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("restyle-mesh-export-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

scene::Stream golden(const std::string& name) {
  std::vector<scene::Stream> frames;
  std::string error;
  EXPECT_TRUE(scene::loadCapture(std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/" + name + ".rsf", frames, error))
      << error;
  return frames.empty() ? scene::Stream{} : frames.back();
}

// What the Frame says each object holds: its non-degenerate triangles as
// welded locations.
struct FrameObject {
  std::vector<std::array<uint32_t, 3>> triangles;
  std::set<uint32_t> locations;
  std::set<uint32_t> all_locations;  // of its triangles, lines and points
};
std::vector<FrameObject> frameObjects(const scene::Stream& s, scene::Frame& f) {
  scene::buildFrame(s, scene::BuildOptions{}, f);
  std::vector<FrameObject> out(f.objects.size());
  for (const scene::Triangle& t : f.triangles) {
    if (t.flags & scene::kTriangleDegenerate) continue;
    std::array<uint32_t, 3> l;
    for (int k = 0; k < 3; ++k) l[k] = f.vertices[t.v[k]].location;
    out[t.object].triangles.push_back(l);
    out[t.object].locations.insert(l.begin(), l.end());
  }
  std::vector<uint32_t> object_of(s.batches.size(), 0);
  for (uint32_t o = 0; o < f.objects.size(); ++o)
    for (uint32_t b = 0; b < f.objects[o].batch_count; ++b) object_of[f.objects[o].first_batch + b] = o;
  auto add = [&](uint32_t v) { out[object_of[f.vertices[v].batch]].all_locations.insert(f.vertices[v].location); };
  for (const scene::Segment& sg : f.segments) add(sg.v[0]), add(sg.v[1]);
  for (uint32_t v : f.points) add(v);
  for (FrameObject& o : out) o.all_locations.insert(o.locations.begin(), o.locations.end());
  return out;
}

// One object of a file read back: its triangles (by exactly equal
// position), vertex count and faces of every kind.
struct LoadedObject {
  std::vector<std::array<float, 3>> positions;  // eye space when the reader gave node matrices
  std::vector<std::array<uint32_t, 3>> triangles;
  uint64_t vertices = 0, faces = 0, lines = 0, points = 0;
};

void multiply(const aiMatrix4x4& m, std::array<float, 3>& p) {
  aiVector3D v(p[0], p[1], p[2]);
  v = m * v;
  p = {v.x, v.y, v.z};
}

// Reads path with assimp; objects are the root's children for glTF and OBJ
// (one per node / "o"), the whole file for PLY. flags: post-processing.
std::vector<LoadedObject> loadAssimp(const std::string& path, unsigned flags, std::string& error) {
  Assimp::Importer imp;
  const aiScene* sc = imp.ReadFile(path, flags);
  if (!sc || !sc->mRootNode) {
    error = imp.GetErrorString();
    return {};
  }
  std::vector<LoadedObject> out;
  auto addMeshes = [&](const aiNode* node, const aiMatrix4x4& to_eye, LoadedObject& o) {
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      const aiMesh* m = sc->mMeshes[node->mMeshes[i]];
      const uint32_t base = uint32_t(o.positions.size());
      for (unsigned v = 0; v < m->mNumVertices; ++v) {
        std::array<float, 3> p{m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z};
        multiply(to_eye, p);
        o.positions.push_back(p);
      }
      o.vertices += m->mNumVertices;
      for (unsigned fi = 0; fi < m->mNumFaces; ++fi) {
        const aiFace& f = m->mFaces[fi];
        if (f.mNumIndices == 3) {
          o.triangles.push_back({base + f.mIndices[0], base + f.mIndices[1], base + f.mIndices[2]});
          ++o.faces;
        } else if (f.mNumIndices == 2) {
          ++o.lines;
        } else if (f.mNumIndices == 1) {
          ++o.points;
        }
      }
    }
  };
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".ply") {
    out.emplace_back();
    std::function<void(const aiNode*)> all = [&](const aiNode* n) {
      addMeshes(n, aiMatrix4x4(), out.back());
      for (unsigned c = 0; c < n->mNumChildren; ++c) all(n->mChildren[c]);
    };
    all(sc->mRootNode);
    return out;
  }
  std::function<void(const aiNode*, const aiMatrix4x4&, LoadedObject&)> walk = [&](const aiNode* n,
                                                                                      const aiMatrix4x4& parent,
                                                                                      LoadedObject& o) {
    const aiMatrix4x4 m = parent * n->mTransformation;
    addMeshes(n, m, o);
    for (unsigned c = 0; c < n->mNumChildren; ++c) walk(n->mChildren[c], m, o);
  };
  for (unsigned c = 0; c < sc->mRootNode->mNumChildren; ++c) {
    LoadedObject o;
    walk(sc->mRootNode->mChildren[c], sc->mRootNode->mTransformation, o);
    if (o.vertices) out.push_back(std::move(o));
  }
  return out;
}

// Reads a .glb/.gltf with tinygltf: per node with a mesh, its vertices in
// the mesh's own space and its triangles.
std::vector<LoadedObject> loadTinygltf(const std::string& path, std::string& error) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string warn;
  const bool ok = path.ends_with(".glb") ? loader.LoadBinaryFromFile(&model, &error, &warn, path)
                                         : loader.LoadASCIIFromFile(&model, &error, &warn, path);
  if (!ok) return {};
  std::vector<LoadedObject> out;
  for (const tinygltf::Node& node : model.nodes) {
    if (node.mesh < 0) continue;
    LoadedObject o;
    for (const tinygltf::Primitive& p : model.meshes[size_t(node.mesh)].primitives) {
      const tinygltf::Accessor& pa = model.accessors[size_t(p.attributes.at("POSITION"))];
      const tinygltf::BufferView& pv = model.bufferViews[size_t(pa.bufferView)];
      const uint32_t base = uint32_t(o.positions.size());
      for (size_t v = 0; v < pa.count; ++v) {
        std::array<float, 3> q;
        std::memcpy(q.data(), model.buffers[size_t(pv.buffer)].data.data() + pv.byteOffset + pa.byteOffset + v * 12, 12);
        o.positions.push_back(q);
      }
      o.vertices += pa.count;
      const tinygltf::Accessor& ia = model.accessors[size_t(p.indices)];
      const tinygltf::BufferView& iv = model.bufferViews[size_t(ia.bufferView)];
      std::vector<uint32_t> idx(ia.count);
      std::memcpy(idx.data(), model.buffers[size_t(iv.buffer)].data.data() + iv.byteOffset + ia.byteOffset, ia.count * 4);
      if (p.mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < idx.size(); i += 3) o.triangles.push_back({base + idx[i], base + idx[i + 1], base + idx[i + 2]});
        o.faces += idx.size() / 3;
      } else if (p.mode == TINYGLTF_MODE_LINE) {
        o.lines += idx.size() / 2;
      } else {
        o.points += idx.size();
      }
    }
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<Component> loadedComponents(const LoadedObject& o) {
  const std::vector<uint32_t> id = weldExact(o.positions);
  std::vector<std::array<uint32_t, 3>> t;
  for (const auto& f : o.triangles) t.push_back({id[f[0]], id[f[1]], id[f[2]]});
  return components(t);
}
// Distinct positions among the triangles' corners.
size_t distinctPositions(const LoadedObject& o) {
  const std::vector<uint32_t> id = weldExact(o.positions);
  std::set<uint32_t> used;
  for (const auto& t : o.triangles)
    for (uint32_t v : t) used.insert(id[v]);
  return used.size();
}

// Exports the stream in every format and checks each file read back.
void checkAllFormats(const std::string& name, const scene::Stream& s, bool check_genus) {
  scene::Frame frame;
  const std::vector<FrameObject> fobj = frameObjects(s, frame);
  exporter::MeshScene ms;
  std::string error;
  ASSERT_TRUE(exporter::buildMeshScene(s, exporter::ExportOptions{}, ms, error)) << error;
  uint64_t frame_triangles = 0, frame_objects = 0;
  for (const FrameObject& o : fobj) frame_triangles += o.triangles.size(), frame_objects += !o.triangles.empty();
  EXPECT_EQ(ms.triangles, frame_triangles);
  EXPECT_EQ(ms.lines, frame.segments.size());
  EXPECT_EQ(ms.points, frame.points.size());
  // The objects written, in Frame order, with their triangles.
  std::vector<const FrameObject*> written;
  for (const exporter::MeshObject& mo : ms.objects) written.push_back(&fobj[mo.frame_object]);
  uint64_t written_with_triangles = 0;
  for (const auto* o : written) written_with_triangles += !o->triangles.empty();
  EXPECT_EQ(written_with_triangles, frame_objects);

  for (const char* ext : kFormats) {
    SCOPED_TRACE(name + "." + ext);
    const std::string path = (tempDir() / (name + "." + ext)).string();
    exporter::MeshScene written_ms;
    ASSERT_TRUE(exporter::exportMesh(s, exporter::ExportOptions{}, path, error, &written_ms)) << error;
    const bool gltf = std::string(ext) == "glb" || std::string(ext) == "gltf";
    const bool ply = std::string(ext) == "ply";
    if (gltf) {
      const auto problems = validateGltfFile(path);
      EXPECT_TRUE(problems.empty()) << problems.size() << " problems, first: " << problems.front();
      std::vector<LoadedObject> tg = loadTinygltf(path, error);
      ASSERT_EQ(tg.size(), ms.objects.size()) << error;
      for (size_t o = 0; o < tg.size(); ++o) {
        uint64_t v = 0, tri = 0;
        for (const auto& p : ms.objects[o].parts) v += p.positions.size(), tri += p.mode == exporter::MeshMode::Triangles ? p.indices.size() / 3 : 0;
        EXPECT_EQ(tg[o].vertices, v) << "object " << o;
        EXPECT_EQ(tg[o].faces, tri) << "object " << o;
        EXPECT_EQ(tg[o].faces, written[o]->triangles.size()) << "object " << o;
        // Connected, not a soup: as many distinct positions as welded locations.
        EXPECT_EQ(distinctPositions(tg[o]), written[o]->locations.size()) << "object " << o;
        if (check_genus) {
          EXPECT_EQ(loadedComponents(tg[o]), components(written[o]->triangles)) << "object " << o;
        }
      }
    }
    // assimp: its OBJ and PLY readers unweld (a vertex per face corner), so
    // those are joined again; its glTF reader keeps the file's vertices.
    std::vector<LoadedObject> as = loadAssimp(path, gltf ? 0u : unsigned(aiProcess_JoinIdenticalVertices), error);
    ASSERT_FALSE(as.empty()) << "assimp: " << error;
    if (ply) {
      ASSERT_EQ(as.size(), 1u);
      EXPECT_EQ(as[0].faces, frame_triangles);
      size_t locations = 0;
      for (const auto* o : written) locations += o->locations.size();
      // Distinct positions over the frame: objects may share a location.
      std::set<uint32_t> all;
      for (const auto* o : written) all.insert(o->locations.begin(), o->locations.end());
      EXPECT_EQ(distinctPositions(as[0]), all.size());
      if (check_genus) {
        std::vector<std::array<uint32_t, 3>> t;
        for (const auto* o : written) t.insert(t.end(), o->triangles.begin(), o->triangles.end());
        EXPECT_EQ(loadedComponents(as[0]), components(t));
      }
      continue;
    }
    // OBJ: assimp gives objects with triangles (lines and points too).
    std::vector<LoadedObject> with_faces;
    for (auto& o : as)
      if (o.faces || o.lines || o.points) with_faces.push_back(o);
    ASSERT_EQ(with_faces.size(), ms.objects.size());
    for (size_t o = 0; o < with_faces.size(); ++o) {
      EXPECT_EQ(with_faces[o].faces, written[o]->triangles.size()) << "object " << o;
      EXPECT_EQ(distinctPositions(with_faces[o]), written[o]->locations.size()) << "object " << o;
      if (gltf) {
        uint64_t v = 0;
        for (const auto& p : ms.objects[o].parts) v += p.positions.size();
        EXPECT_EQ(with_faces[o].vertices, v) << "object " << o;
      }
      if (check_genus) {
        EXPECT_EQ(loadedComponents(with_faces[o]), components(written[o]->triangles)) << "object " << o;
      }
      // Placement: the node matrices take object space back to the Frame's
      // eye-space locations (assimp's positions went through them).
      double extent = 0;
      for (const auto& l : frame.locations)
        for (float c : l) extent = std::max(extent, std::fabs(double(c)));
      std::vector<std::array<float, 3>> expected;
      for (uint32_t l : written[o]->all_locations) expected.push_back(frame.locations[l]);
      size_t misplaced = 0;
      for (const auto& p : with_faces[o].positions) {
        double best = INFINITY;
        for (const auto& e : expected)
          best = std::min(best, std::max({std::fabs(double(p[0]) - e[0]), std::fabs(double(p[1]) - e[1]),
                                          std::fabs(double(p[2]) - e[2])}));
        misplaced += !(best <= 1e-4 * extent);
      }
      EXPECT_EQ(misplaced, 0u) << "object " << o << ": vertices farther than 1e-4 of the extent from the Frame's";
    }
  }
}

TEST(MeshExport, DemoFrameInEveryFormat) { checkAllFormats("demo", golden("demo"), true); }

TEST(MeshExport, GearsInEveryFormat) {
  const scene::Stream s = golden("gears");
  checkAllFormats("gears", s, true);
  // What the reconstruction says of each gear: its closed components.
  scene::Frame f;
  const auto objs = frameObjects(s, f);
  size_t closed = 0;
  for (const auto& o : objs)
    for (const Component& c : components(o.triangles)) closed += c.closed;
  RecordProperty("closed_components", int(closed));
}

// Hand-built closed meshes of known genus: the export keeps it.
void checkGenus(const scene::testing::Mesh& mesh, int64_t genus, const std::string& name) {
  scene::testing::StreamBuilder b;
  b.add(mesh, scene::testing::genericView());
  for (const char* ext : kFormats) {
    SCOPED_TRACE(name + "." + ext);
    const std::string path = (tempDir() / (name + "." + ext)).string();
    std::string error;
    ASSERT_TRUE(exporter::exportMesh(b.stream, exporter::ExportOptions{}, path, error)) << error;
    std::vector<LoadedObject> as = loadAssimp(path, aiProcess_JoinIdenticalVertices, error);
    ASSERT_EQ(as.size(), 1u) << error;
    const auto comps = loadedComponents(as[0]);
    ASSERT_EQ(comps.size(), 1u);
    EXPECT_TRUE(comps[0].closed);
    EXPECT_EQ(comps[0].euler, 2 - 2 * genus);
    EXPECT_EQ(as[0].faces, mesh.triangleCount());
    EXPECT_EQ(distinctPositions(as[0]), mesh.positions.size());
  }
}

TEST(MeshExport, TorusKeepsGenusOne) { checkGenus(scene::testing::torus(24, 12), 1, "torus"); }
TEST(MeshExport, SphereKeepsGenusZero) { checkGenus(scene::testing::icosphere(2), 0, "sphere"); }

// Vertices split where normals differ, and only there: a cube with one
// normal per face has 24 glTF vertices over 8 positions, 12 triangles.
TEST(MeshExport, SplitsWhereNormalsDiffer) {
  scene::testing::StreamBuilder b;
  b.add(scene::testing::coloredCube(), scene::testing::genericView());
  exporter::MeshScene ms;
  std::string error;
  ASSERT_TRUE(exporter::buildMeshScene(b.stream, exporter::ExportOptions{}, ms, error)) << error;
  ASSERT_EQ(ms.objects.size(), 1u);
  ASSERT_EQ(ms.objects[0].parts.size(), 1u);
  EXPECT_EQ(ms.objects[0].parts[0].positions.size(), 24u);
  EXPECT_EQ(ms.triangles, 12u);
  const std::vector<uint32_t> ids = weldExact(ms.objects[0].parts[0].positions);
  EXPECT_EQ(std::set<uint32_t>(ids.begin(), ids.end()).size(), 8u);
}

// Object space: vertices as the program sent them, nodes with the
// modelview; eye space: the same points, identity nodes.
TEST(MeshExport, ObjectAndEyeSpace) {
  scene::testing::StreamBuilder b;
  const auto mv = scene::testing::translate(0, 0, -6) * scene::testing::rotate(30, 0, 1, 0);
  b.add(scene::testing::cube(), mv);
  exporter::MeshScene obj, eye;
  std::string error;
  exporter::ExportOptions o;
  ASSERT_TRUE(exporter::buildMeshScene(b.stream, o, obj, error)) << error;
  o.object_space = false;
  ASSERT_TRUE(exporter::buildMeshScene(b.stream, o, eye, error)) << error;
  EXPECT_EQ(obj.objects[0].matrix, mv);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(eye.objects[0].matrix[i], i % 5 == 0 ? 1.0f : 0.0f);
  for (const auto& p : obj.objects[0].parts[0].positions)
    for (float c : p) EXPECT_NEAR(std::fabs(c), 1.0f, 1e-5f);
  ASSERT_TRUE(obj.camera.has_value());
  EXPECT_TRUE(obj.camera->perspective);
  EXPECT_NEAR(obj.camera->yfov, 60.0 * M_PI / 180.0, 1e-5);
  EXPECT_NEAR(obj.camera->znear, 0.1, 1e-5);
  EXPECT_NEAR(obj.camera->zfar, 100.0, 1e-2);
}

// The command line: bad input gets one clear line and a non-zero exit.
struct CliRun {
  int rc;
  std::string err;
};
CliRun restyle(const std::string& args) {
  const std::string log = (tempDir() / "stderr.txt").string();
  const int st = std::system((std::string(RESTYLE_BINARY) + " " + args + " 2>" + log + " >/dev/null").c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, exporter::testing::readFile(log)};
}

TEST(MeshExportCli, WritesAndRefusesBadInput) {
  const std::string demo = std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/demo.rsf";
  const std::string out = (tempDir() / "cli.glb").string();
  CliRun r = restyle("export " + demo + " -o " + out);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(validateGltfFile(out).empty());
  r = restyle("export " + demo + " -o " + (tempDir() / "x.stl").string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("unknown output format"), std::string::npos) << r.err;
  r = restyle("export " + demo + " -o " + out + " --frame 99");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--frame 99"), std::string::npos) << r.err;
  r = restyle("export " + demo + " -o /nonexistent-dir/x.ply");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("/nonexistent-dir/x.ply: cannot create"), std::string::npos) << r.err;
  // A truncated capture is refused by the loader with its reason.
  const std::string bytes = exporter::testing::readFile(demo);
  const std::string cut = (tempDir() / "cut.rsf").string();
  std::FILE* f = std::fopen(cut.c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size() / 2, f);
  std::fclose(f);
  r = restyle("export " + cut + " -o " + out);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("cut.rsf"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

namespace {

// The glTF checks find what they look for: a file broken on purpose.
TEST(MeshExport, ValidatorFindsBrokenFiles) {
  scene::testing::StreamBuilder b;
  b.add(scene::testing::cube(), scene::testing::genericView());
  std::string error;
  const std::string gltf = (tempDir() / "broken.gltf").string(), glb = (tempDir() / "broken.glb").string();
  ASSERT_TRUE(exporter::exportMesh(b.stream, exporter::ExportOptions{}, gltf, error)) << error;
  ASSERT_TRUE(exporter::exportMesh(b.stream, exporter::ExportOptions{}, glb, error)) << error;
  ASSERT_TRUE(validateGltfFile(gltf).empty());
  ASSERT_TRUE(validateGltfFile(glb).empty());
  auto rewrite = [](const std::string& path, const std::string& from, const std::string& to) {
    std::string s = exporter::testing::readFile(path);
    const size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(s.data(), 1, s.size(), f);
    std::fclose(f);
  };
  rewrite(gltf, "\"min\"", "\"mix\"");
  EXPECT_FALSE(validateGltfFile(gltf).empty());
  rewrite(gltf, "\"2.0\"", "\"1.0\"");
  const auto problems = validateGltfFile(gltf);
  EXPECT_TRUE(std::any_of(problems.begin(), problems.end(),
                          [](const std::string& p) { return p.find("asset.version") != std::string::npos; }));
  std::string bytes = exporter::testing::readFile(glb);
  bytes[8] ^= 4;  // the header's total length
  std::FILE* f = std::fopen(glb.c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  EXPECT_FALSE(validateGltfFile(glb).empty());
}

}  // namespace
