// Eye space from clip positions with an assumed field of view (issue 13):
// the crease and normal error against the error of the assumption.
//
// A draw captured after a vertex shader whose projection is not among the
// program's uniforms gets its eye space from near and far fitted to the
// clip positions and an assumed vertical field of view (intercept/glsl/
// camera.h). Screen positions stay exact; eye-space angles do not. Here
// three meshes (a cube, a torus, a folded heightfield) are drawn under a
// known perspective (50 degrees); their clip positions are taken back to an
// eye space with each assumed field of view, the Frame is built from those
// positions, and its crease flags, silhouette flags and face normals are
// compared with the Frame built from the true eye space.
//
// usage: restyle_bench_fov      (prints Markdown; exits 1 if the true field
//                               of view does not reproduce the reference)
#include <cmath>
#include <cstdio>
#include <vector>

#include "intercept/glsl/camera.h"
#include "tests/unit/frame_testing.h"

using namespace restyle::scene;
using namespace restyle::scene::testing;
namespace glsl = restyle::intercept::glsl;

namespace {

constexpr double kTrueFov = 50, kAspect = 4.0 / 3.0, kNear = 0.5, kFar = 50;

struct Scene {
  const char* name;
  Mesh mesh;
  Mat4 modelview;
  double crease_degrees;  // near the mesh's own dihedral angles, so that flags can flip
};

// The Frame of the mesh with positions given in eye space under projection p.
Frame buildEye(const Mesh& mesh, const std::vector<std::array<float, 3>>& eye, const Mat4& p, double crease) {
  View v = perspectiveView(kNear, kFar, kTrueFov);
  v.projection = p;
  StreamBuilder b(v);
  Mesh m = mesh;
  m.positions = eye;
  m.normals.clear();  // face normals from the positions, as for a captured draw
  b.addTriangles(m, identity());
  return build(b.stream, kNeedAll, crease);
}

struct Errors {
  uint64_t edges = 0, crease_diff = 0, silhouette_diff = 0, creases = 0;
  double normal_mean = 0, normal_max = 0;  // degrees
  bool same_topology = true;
};

Errors compare(const Frame& ref, const Frame& got) {
  Errors e;
  e.edges = ref.edges.size();
  if (got.edges.size() != ref.edges.size() || got.face_normals.size() != ref.face_normals.size()) {
    e.same_topology = false;
    return e;
  }
  for (size_t i = 0; i < ref.edges.size(); ++i) {
    if (ref.edges[i].location != got.edges[i].location) e.same_topology = false;
    const uint32_t a = ref.edges[i].flags, b = got.edges[i].flags;
    e.creases += (a & kEdgeCrease) != 0;
    e.crease_diff += ((a ^ b) & kEdgeCrease) != 0;
    e.silhouette_diff += ((a ^ b) & kEdgeSilhouette) != 0;
  }
  double sum = 0;
  for (size_t t = 0; t < ref.face_normals.size(); ++t) {
    const double deg = angleBetween(v3(ref.face_normals[t]), v3(got.face_normals[t])) * 180.0 / 3.14159265358979;
    sum += deg;
    e.normal_max = std::max(e.normal_max, deg);
  }
  e.normal_mean = ref.face_normals.empty() ? 0 : sum / double(ref.face_normals.size());
  return e;
}

}  // namespace

int main() {
  const Mat4 truth = perspective(kTrueFov, kAspect, kNear, kFar);
  std::vector<Scene> scenes = {
      {"cube", cube(), translate(0.3, -0.2, -6) * rotate(35, 1, 1, 0), 60},
      {"torus 48x24", torus(48, 24), translate(-0.4, 0.1, -5) * rotate(60, 1, 0.3, 0), 12},
      {"heightfield 40x40", heightfield(40, 40, 0.4), translate(0, -0.3, -4) * rotate(-55, 1, 0, 0), 8},
  };
  const double fovs[] = {30, 40, 45, 50, 55, 60, 70, 90};
  std::printf("Command: `build/bin/restyle_bench_fov`. Each mesh is drawn under a %g-degree perspective; its clip\n"
              "positions are taken back to an eye space with near and far fitted and the field of view\n"
              "assumed (as for a captured draw whose projection is not a uniform); the Frame built from\n"
              "them is compared with the one built from the true eye space (crease thresholds: cube 60,\n"
              "torus 12, heightfield 8 degrees, near their own dihedral angles).\n"
              "Screen positions are exact at every assumption; silhouettes depend on the screen only.\n\n",
              kTrueFov);
  std::printf("| mesh | assumed FOV | FOV error | creases (true) | crease flags differing | silhouette flags differing | face normal error mean / max |\n");
  std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  bool ok = true;
  for (const Scene& sc : scenes) {
    // The reference: the true eye space.
    std::vector<std::array<float, 3>> eye_true;
    std::vector<float> clip;
    for (const auto& p : sc.mesh.positions) {
      const Vec4 e = apply(sc.modelview, {p[0], p[1], p[2], 1});
      eye_true.push_back({float(e[0]), float(e[1]), float(e[2])});
      const Vec4 c = apply(truth, e);
      clip.insert(clip.end(), {float(c[0]), float(c[1]), float(c[2]), float(c[3])});
    }
    const Frame ref = buildEye(sc.mesh, eye_true, truth, sc.crease_degrees);
    for (double fov : fovs) {
      std::vector<float> c = clip;
      const uint32_t n = uint32_t(c.size() / 4);
      const glsl::Camera cam = glsl::findCamera({}, c.data(), n, 4, float(kAspect), float(fov));
      glsl::toEye(cam.projection, c.data(), n, 4);
      std::vector<std::array<float, 3>> eye;
      for (uint32_t i = 0; i < n; ++i) eye.push_back({c[4 * i], c[4 * i + 1], c[4 * i + 2]});
      Mat4 p{};
      for (int i = 0; i < 16; ++i) p[size_t(i)] = cam.projection[size_t(i)];
      const Errors e = compare(ref, buildEye(sc.mesh, eye, p, sc.crease_degrees));
      if (fov == kTrueFov && (e.crease_diff || e.silhouette_diff || e.normal_max > 0.05 || !e.same_topology)) ok = false;
      if (!e.same_topology) ok = false;
      std::printf("| %s | %g | %+g | %llu | %llu (%.1f%%) | %llu | %.2f / %.2f deg |\n", sc.name, fov, fov - kTrueFov,
                  static_cast<unsigned long long>(e.creases), static_cast<unsigned long long>(e.crease_diff),
                  e.edges ? 100.0 * double(e.crease_diff) / double(e.edges) : 0.0,
                  static_cast<unsigned long long>(e.silhouette_diff), e.normal_mean, e.normal_max);
    }
  }
  if (!ok) std::printf("\n**Check failed**: the true field of view must reproduce the reference exactly.\n");
  return ok ? 0 : 1;
}
