#include "tests/export/mesh_check.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>

namespace restyle::exporter::testing {

using nlohmann::json;

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

namespace {

uint32_t u32(const std::string& s, size_t at) {
  uint32_t v = 0;
  if (at + 4 <= s.size()) std::memcpy(&v, s.data() + at, 4);
  return v;
}

size_t componentSize(int t) {
  switch (t) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
  }
  return 0;
}
size_t componentCount(const std::string& t) {
  static const std::map<std::string, size_t> n{{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                               {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}};
  auto it = n.find(t);
  return it == n.end() ? 0 : it->second;
}

struct Checker {
  std::vector<std::string> problems;
  void fail(const std::string& p) { problems.push_back(p); }
};

}  // namespace

std::vector<std::string> validateGltfFile(const std::string& path) {
  Checker c;
  const std::string bytes = readFile(path);
  const bool glb = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  std::string json_text;
  std::string bin;
  bool has_bin = false;
  if (glb) {
    // GLB: 12-byte header (magic, version 2, total length), then chunks of
    // (length, type, data), each length a multiple of 4; JSON first,
    // padded with spaces; an optional BIN chunk second, padded with zeros.
    if (bytes.size() < 20) return {"glb: shorter than its header"};
    if (u32(bytes, 4) != 2) c.fail("glb: version " + std::to_string(u32(bytes, 4)) + ", not 2");
    if (u32(bytes, 8) != bytes.size()) c.fail("glb: header length " + std::to_string(u32(bytes, 8)) + " != file size");
    size_t at = 12;
    int chunk = 0;
    while (at + 8 <= bytes.size()) {
      const uint32_t len = u32(bytes, at), type = u32(bytes, at + 4);
      if (len % 4) c.fail("glb: chunk " + std::to_string(chunk) + " length not a multiple of 4");
      if (at + 8 + len > bytes.size()) {
        c.fail("glb: chunk " + std::to_string(chunk) + " runs past the end");
        break;
      }
      const std::string data = bytes.substr(at + 8, len);
      if (chunk == 0) {
        if (type != 0x4E4F534A) c.fail("glb: first chunk is not JSON");
        json_text = data;
        const size_t end = json_text.find_last_not_of(' ');
        if (end != std::string::npos && json_text.size() - end - 1 > 3) c.fail("glb: JSON padded with more than 3 spaces");
      } else if (chunk == 1) {
        if (type != 0x004E4942) c.fail("glb: second chunk is not BIN");
        bin = data;
        has_bin = true;
      }
      at += 8 + len;
      ++chunk;
    }
    if (at != bytes.size()) c.fail("glb: trailing bytes after the chunks");
  } else {
    json_text = bytes;
  }
  json j = json::parse(json_text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return {"the JSON does not parse"};

  if (!j.contains("asset") || j["asset"].value("version", "") != "2.0") c.fail("asset.version is not \"2.0\"");

  // Buffer contents: the BIN chunk, or the data: URI (decoded by tinygltf,
  // whose loader must also accept the file).
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool loaded = glb ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                          : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!loaded) return {"tinygltf refuses it: " + err};
  if (!warn.empty()) c.fail("tinygltf warns: " + warn);

  const json& buffers = j.value("buffers", json::array());
  std::vector<size_t> buffer_length;
  for (size_t i = 0; i < buffers.size(); ++i) {
    const size_t len = buffers[i].value("byteLength", size_t(0));
    if (len == 0) c.fail("buffer " + std::to_string(i) + ": byteLength missing or 0");
    if (glb && i == 0 && !buffers[i].contains("uri")) {
      if (!has_bin) c.fail("glb: buffer 0 has no uri and there is no BIN chunk");
      else if (bin.size() < len || bin.size() > len + 3) c.fail("glb: BIN chunk length does not match buffer 0");
    } else if (!buffers[i].contains("uri")) {
      c.fail("buffer " + std::to_string(i) + ": no uri");
    }
    if (i < model.buffers.size() && model.buffers[i].data.size() < len)
      c.fail("buffer " + std::to_string(i) + ": data shorter than byteLength");
    buffer_length.push_back(len);
  }

  const json& views = j.value("bufferViews", json::array());
  for (size_t i = 0; i < views.size(); ++i) {
    const json& v = views[i];
    const std::string n = "bufferView " + std::to_string(i);
    const size_t b = v.value("buffer", size_t(-1));
    if (b >= buffer_length.size()) {
      c.fail(n + ": no such buffer");
      continue;
    }
    const size_t off = v.value("byteOffset", size_t(0)), len = v.value("byteLength", size_t(0));
    if (len == 0) c.fail(n + ": byteLength missing or 0");
    if (off + len > buffer_length[b]) c.fail(n + ": runs past its buffer");
    if (v.contains("byteStride")) {
      const int s = v["byteStride"];
      if (s < 4 || s > 252 || s % 4) c.fail(n + ": byteStride not in 4..252 and a multiple of 4");
    }
    if (v.contains("target") && v["target"] != 34962 && v["target"] != 34963) c.fail(n + ": bad target");
  }

  const json& accessors = j.value("accessors", json::array());
  auto accessorFloats = [&](size_t a, std::vector<float>& out) -> bool {
    const tinygltf::Accessor& acc = model.accessors[a];
    if (acc.componentType != 5126 || acc.bufferView < 0) return false;
    const tinygltf::BufferView& bv = model.bufferViews[size_t(acc.bufferView)];
    const size_t comps = componentCount(accessors[a].value("type", ""));
    const size_t stride = bv.byteStride ? bv.byteStride : comps * 4;
    const auto& data = model.buffers[size_t(bv.buffer)].data;
    out.resize(acc.count * comps);
    for (size_t e = 0; e < acc.count; ++e) {
      const size_t at = bv.byteOffset + acc.byteOffset + e * stride;
      if (at + comps * 4 > data.size()) return false;
      std::memcpy(out.data() + e * comps, data.data() + at, comps * 4);
    }
    return true;
  };
  for (size_t i = 0; i < accessors.size(); ++i) {
    const json& a = accessors[i];
    const std::string n = "accessor " + std::to_string(i);
    const int ct = a.value("componentType", 0);
    const size_t cs = componentSize(ct), cc = componentCount(a.value("type", ""));
    const size_t count = a.value("count", size_t(0));
    if (!cs) c.fail(n + ": bad componentType");
    if (!cc) c.fail(n + ": bad type");
    if (count == 0) c.fail(n + ": count missing or 0");
    if (!a.contains("bufferView")) continue;
    const size_t bv = a["bufferView"];
    if (bv >= views.size()) {
      c.fail(n + ": no such bufferView");
      continue;
    }
    const size_t off = a.value("byteOffset", size_t(0));
    const size_t view_off = views[bv].value("byteOffset", size_t(0)), view_len = views[bv].value("byteLength", size_t(0));
    const size_t elem = cs * cc, stride = views[bv].value("byteStride", elem);
    if (cs && (off % cs || (view_off + off) % cs)) c.fail(n + ": not aligned to its component size");
    if (count && off + (count - 1) * stride + elem > view_len) c.fail(n + ": runs past its bufferView");
    if (a.contains("min") != a.contains("max")) c.fail(n + ": min without max or max without min");
  }

  // Primitive rules (spec 3.7.2.1 and the attribute table).
  const json& meshes = j.value("meshes", json::array());
  const size_t material_count = j.value("materials", json::array()).size();
  for (size_t m = 0; m < meshes.size(); ++m) {
    const json& prims = meshes[m].value("primitives", json::array());
    if (prims.empty()) c.fail("mesh " + std::to_string(m) + ": no primitives");
    for (size_t p = 0; p < prims.size(); ++p) {
      const std::string n = "mesh " + std::to_string(m) + " primitive " + std::to_string(p);
      const json& attrs = prims[p].value("attributes", json::object());
      if (!attrs.contains("POSITION")) {
        c.fail(n + ": no POSITION");
        continue;
      }
      const int mode = prims[p].value("mode", 4);
      if (mode < 0 || mode > 6) c.fail(n + ": bad mode");
      if (prims[p].contains("material") && prims[p]["material"].get<size_t>() >= material_count)
        c.fail(n + ": no such material");
      size_t vertex_count = 0;
      bool first = true;
      for (const auto& [name, idx_json] : attrs.items()) {
        const size_t ai = idx_json;
        if (ai >= accessors.size()) {
          c.fail(n + ": " + name + ": no such accessor");
          continue;
        }
        const json& a = accessors[ai];
        const size_t count = a.value("count", size_t(0));
        if (first) vertex_count = count, first = false;
        else if (count != vertex_count) c.fail(n + ": " + name + " count differs from the other attributes");
        if (a.contains("bufferView")) {
          const json& v = views[a["bufferView"].get<size_t>()];
          if (v.contains("target") && v["target"] != 34962) c.fail(n + ": " + name + " view target not ARRAY_BUFFER");
          // Vertex attributes: offsets and strides multiples of 4.
          if ((v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0))) % 4) c.fail(n + ": " + name + " not 4-byte aligned");
        }
        std::vector<float> f;
        const bool floats = accessorFloats(ai, f);
        if (name == "POSITION" || name == "NORMAL") {
          if (a.value("type", "") != "VEC3" || a.value("componentType", 0) != 5126) c.fail(n + ": " + name + " not float VEC3");
        }
        if (name == "POSITION") {
          if (!a.contains("min") || !a.contains("max")) {
            c.fail(n + ": POSITION without min and max");
          } else if (floats) {
            for (int k = 0; k < 3; ++k) {
              float lo = INFINITY, hi = -INFINITY;
              for (size_t e = 0; e < count; ++e) lo = std::min(lo, f[e * 3 + k]), hi = std::max(hi, f[e * 3 + k]);
              if (float(a["min"][k].get<double>()) != lo || float(a["max"][k].get<double>()) != hi)
                c.fail(n + ": POSITION min/max do not match the data");
            }
          }
        }
        if (name == "NORMAL" && floats)
          for (size_t e = 0; e < count; ++e) {
            const double l = std::sqrt(double(f[e * 3]) * f[e * 3] + double(f[e * 3 + 1]) * f[e * 3 + 1] +
                                       double(f[e * 3 + 2]) * f[e * 3 + 2]);
            if (!(std::fabs(l - 1) < 5e-4)) {
              c.fail(n + ": NORMAL " + std::to_string(e) + " not unit length");
              break;
            }
          }
        if (name == "COLOR_0") {
          const std::string t = a.value("type", "");
          const int ct = a.value("componentType", 0);
          if ((t != "VEC3" && t != "VEC4") || !(ct == 5126 || ((ct == 5121 || ct == 5123) && a.value("normalized", false))))
            c.fail(n + ": COLOR_0 not VEC3/VEC4 float or normalized unsigned");
          if (floats)
            for (float v : f)
              if (!(v >= 0 && v <= 1)) {
                c.fail(n + ": COLOR_0 outside [0, 1]");
                break;
              }
        }
      }
      if (prims[p].contains("indices")) {
        const size_t ai = prims[p]["indices"];
        if (ai >= model.accessors.size()) {
          c.fail(n + ": no such index accessor");
          continue;
        }
        const tinygltf::Accessor& acc = model.accessors[ai];
        if (accessors[ai].value("type", "") != "SCALAR" ||
            !(acc.componentType == 5121 || acc.componentType == 5123 || acc.componentType == 5125))
          c.fail(n + ": indices not an unsigned SCALAR");
        if (acc.bufferView >= 0) {
          const json& v = views[size_t(acc.bufferView)];
          if (v.contains("byteStride")) c.fail(n + ": index bufferView has a byteStride");
          if (v.contains("target") && v["target"] != 34963) c.fail(n + ": index view target not ELEMENT_ARRAY_BUFFER");
          const tinygltf::BufferView& bv = model.bufferViews[size_t(acc.bufferView)];
          const auto& data = model.buffers[size_t(bv.buffer)].data;
          const size_t cs = componentSize(acc.componentType);
          for (size_t e = 0; e < acc.count && cs; ++e) {
            const size_t at = bv.byteOffset + acc.byteOffset + e * cs;
            uint32_t idx = 0;
            if (at + cs > data.size()) {
              c.fail(n + ": index data past the buffer");
              break;
            }
            std::memcpy(&idx, data.data() + at, cs);
            if (idx >= vertex_count) {
              c.fail(n + ": index " + std::to_string(idx) + " out of range of " + std::to_string(vertex_count));
              break;
            }
          }
        }
        const size_t per = mode == 4 ? 3 : mode == 1 ? 2 : 1;
        if (acc.count % per) c.fail(n + ": index count not a multiple of " + std::to_string(per));
      }
    }
  }

  const json& nodes = j.value("nodes", json::array());
  const size_t camera_count = j.value("cameras", json::array()).size();
  for (size_t i = 0; i < nodes.size(); ++i) {
    const json& nd = nodes[i];
    const std::string n = "node " + std::to_string(i);
    if (nd.contains("mesh") && nd["mesh"].get<size_t>() >= meshes.size()) c.fail(n + ": no such mesh");
    if (nd.contains("camera") && nd["camera"].get<size_t>() >= camera_count) c.fail(n + ": no such camera");
    if (!nd.contains("matrix")) continue;
    if (nd.contains("translation") || nd.contains("rotation") || nd.contains("scale")) c.fail(n + ": matrix and TRS");
    const auto& m = nd["matrix"];
    if (m.size() != 16) {
      c.fail(n + ": matrix of " + std::to_string(m.size()) + " numbers");
      continue;
    }
    double a[16];
    for (int k = 0; k < 16; ++k) a[k] = m[k];
    // Column-major; must be affine (decomposable to TRS) and invertible.
    if (a[3] != 0 || a[7] != 0 || a[11] != 0 || a[15] != 1) c.fail(n + ": matrix not affine");
    const double det = a[0] * (a[5] * a[10] - a[9] * a[6]) - a[4] * (a[1] * a[10] - a[9] * a[2]) +
                       a[8] * (a[1] * a[6] - a[5] * a[2]);
    if (!(std::fabs(det) > 1e-12)) c.fail(n + ": matrix not invertible");
  }
  const json& cameras = j.value("cameras", json::array());
  for (size_t i = 0; i < cameras.size(); ++i) {
    const json& cam = cameras[i];
    const std::string n = "camera " + std::to_string(i);
    const std::string type = cam.value("type", "");
    if (type == "perspective") {
      const json& p = cam.value("perspective", json::object());
      if (!(p.value("yfov", 0.0) > 0) || !(p.value("znear", 0.0) > 0)) c.fail(n + ": yfov or znear not > 0");
      if (p.contains("zfar") && !(p["zfar"].get<double>() > p.value("znear", 0.0))) c.fail(n + ": zfar <= znear");
      if (p.contains("aspectRatio") && !(p["aspectRatio"].get<double>() > 0)) c.fail(n + ": aspectRatio <= 0");
    } else if (type == "orthographic") {
      const json& o = cam.value("orthographic", json::object());
      if (o.value("xmag", 0.0) == 0 || o.value("ymag", 0.0) == 0) c.fail(n + ": xmag or ymag 0");
      if (!(o.value("znear", -1.0) >= 0) || !(o.value("zfar", 0.0) > o.value("znear", 0.0))) c.fail(n + ": bad znear/zfar");
    } else {
      c.fail(n + ": type '" + type + "'");
    }
  }
  const json& scenes = j.value("scenes", json::array());
  if (j.contains("scene") && j["scene"].get<size_t>() >= scenes.size()) c.fail("no such default scene");
  for (const json& s : scenes)
    for (const json& nd : s.value("nodes", json::array()))
      if (nd.get<size_t>() >= nodes.size()) c.fail("scene names a missing node");
  std::set<std::string> used;
  for (const json& e : j.value("extensionsUsed", json::array())) used.insert(e.get<std::string>());
  for (const json& m : j.value("materials", json::array())) {
    const json extensions = m.value("extensions", json::object());
    for (const auto& [name, v] : extensions.items())
      if (!used.count(name)) c.fail("material extension " + name + " not in extensionsUsed");
  }
  return c.problems;
}

std::vector<uint32_t> weldExact(const std::vector<std::array<float, 3>>& positions) {
  std::map<std::array<uint32_t, 3>, uint32_t> ids;
  std::vector<uint32_t> out;
  out.reserve(positions.size());
  for (const auto& p : positions) {
    std::array<uint32_t, 3> b;
    std::memcpy(b.data(), p.data(), 12);
    out.push_back(ids.try_emplace(b, uint32_t(ids.size())).first->second);
  }
  return out;
}

std::vector<Component> components(const std::vector<std::array<uint32_t, 3>>& tris) {
  std::vector<std::array<uint32_t, 3>> t;
  for (const auto& f : tris)
    if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) t.push_back(f);
  std::vector<uint32_t> parent(t.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> edge_faces;
  for (uint32_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = t[i][k], b = t[i][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      edge_faces[{a, b}].push_back(i);
    }
  for (const auto& [e, fs] : edge_faces)
    for (size_t k = 1; k < fs.size(); ++k) parent[find(fs[k])] = find(fs[0]);
  std::map<uint32_t, Component> comp;
  std::map<uint32_t, std::set<uint32_t>> verts;
  for (uint32_t i = 0; i < t.size(); ++i) {
    Component& c = comp[find(i)];
    c.faces++;
    for (uint32_t v : t[i]) verts[find(i)].insert(v);
  }
  std::map<uint32_t, int64_t> edges;
  std::map<uint32_t, bool> open;
  for (const auto& [e, fs] : edge_faces) {
    const uint32_t r = find(fs[0]);
    edges[r]++;
    if (fs.size() != 2) open[r] = true;
  }
  std::vector<Component> out;
  for (auto& [r, c] : comp) {
    c.closed = !open[r];
    c.euler = int64_t(verts[r].size()) - edges[r] + int64_t(c.faces);
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace restyle::exporter::testing
