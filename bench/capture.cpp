// The cost of capturing GLSL draws after their vertex stage (issue 13):
// a program of its own (OSMesa, OpenGL 4.5 compatibility, 640x480) draws
// one indexed mesh of 100k or 1M vertices with a GLSL program every frame
// (a model-view-projection uniform, a colour output), natively and under
// the layer, in alternating runs of the same length:
//   native       no layer;
//   passthrough  LD_PRELOAD=librestyle.so, not recording (nothing captured);
//   recording    LD_PRELOAD, RESTYLE_RECORD=1: every draw captured (shadow
//                program, transform feedback, readback) and recorded into
//                the Stream, nothing drawn.
// Two cameras: "moving" (the model turns every frame: every draw captured
// again) and "still" (nothing changes: an unchanged draw is not captured
// again). The program's own frame time is its wall time per frame with a
// glFinish per frame (the frame boundary of an OSMesa program), the median
// of its frames past the first two; the costs are the medians over the runs
// of each run's ratio to its native run, with their range.
//
//   restyle_bench_capture [--layer PATH] [--runs N] [--frames N] [--sizes 100000,1000000]
//   restyle_bench_capture --program VERTICES FRAMES moving|still   (one run; prints "frame_ms X")
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench/stats.h"

namespace {

constexpr int kW = 640, kH = 480;

const char* kVertex =
    "#version 330 core\n"
    "uniform mat4 mvp;\n"
    "uniform mat4 modelview;\n"
    "layout(location = 0) in vec3 position;\n"
    "layout(location = 1) in vec3 normal;\n"
    "out vec3 v_colour;\n"
    "void main() {\n"
    "  vec3 n = normalize(mat3(modelview) * normal);\n"
    "  v_colour = vec3(0.2) + vec3(0.8, 0.6, 0.4) * max(n.z, 0.0);\n"
    "  gl_Position = mvp * vec4(position, 1.0);\n"
    "}\n";
const char* kFragment =
    "#version 330 core\n"
    "in vec3 v_colour;\n"
    "out vec4 colour;\n"
    "void main() { colour = vec4(v_colour, 1.0); }\n";

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    std::fprintf(stderr, "capture bench: shader: %s\n", log);
    std::exit(1);
  }
  return s;
}

// A sphere of rows x cols vertices (position, normal), indexed triangles.
void sphere(int rows, int cols, std::vector<float>& vertices, std::vector<uint32_t>& indices) {
  for (int r = 0; r < rows; ++r) {
    const float v = float(M_PI) * float(r) / float(rows - 1);
    for (int c = 0; c < cols; ++c) {
      const float u = 2.0f * float(M_PI) * float(c) / float(cols);
      const float n[3] = {std::sin(v) * std::cos(u), std::cos(v), std::sin(v) * std::sin(u)};
      for (float x : n) vertices.push_back(x);
      for (float x : n) vertices.push_back(x);
    }
  }
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const uint32_t a = uint32_t(r * cols + c), b = uint32_t(r * cols + (c + 1) % cols);
      const uint32_t d = a + uint32_t(cols), e = b + uint32_t(cols);
      indices.insert(indices.end(), {a, d, b, b, d, e});
    }
}

// mvp = projection * modelview, modelview = translate(0, 0, -3) * rotateY(angle).
void matrices(float angle, float mvp[16], float mv[16]) {
  const float c = std::cos(angle), s = std::sin(angle);
  const float m[16] = {c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, 0, 0, -3, 1};
  const float f = 1.0f / std::tan(0.5f * 50.0f * float(M_PI) / 180.0f), n = 0.5f, fa = 20.0f;
  const float p[16] = {f * kH / kW, 0, 0, 0, 0, f, 0, 0, 0, 0, (fa + n) / (n - fa), -1, 0, 0, 2 * fa * n / (n - fa), 0};
  std::memcpy(mv, m, sizeof m);
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      float sum = 0;
      for (int k = 0; k < 4; ++k) sum += p[k * 4 + row] * m[col * 4 + k];
      mvp[col * 4 + row] = sum;
    }
}

// One run of the program: prints the median frame time past the first two frames.
int program(int vertices, int frames, bool moving) {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  std::vector<unsigned char> buffer(size_t(kW) * kH * 4);
  if (!ctx || !OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, kW, kH)) {
    std::fprintf(stderr, "capture bench: no OpenGL 4.5 OSMesa context\n");
    return 1;
  }
  const int cols = 1000, rows = std::max(2, vertices / cols);
  std::vector<float> vdata;
  std::vector<uint32_t> idata;
  sphere(rows, cols, vdata, idata);
  const GLuint prog = glCreateProgram();
  glAttachShader(prog, compile(GL_VERTEX_SHADER, kVertex));
  glAttachShader(prog, compile(GL_FRAGMENT_SHADER, kFragment));
  glLinkProgram(prog);
  GLuint vao = 0, vbo = 0, ebo = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vdata.size() * sizeof(float)), vdata.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idata.size() * 4), idata.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 24, nullptr);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 24, reinterpret_cast<void*>(12));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glUseProgram(prog);
  const GLint mvp_at = glGetUniformLocation(prog, "mvp"), mv_at = glGetUniformLocation(prog, "modelview");
  glEnable(GL_DEPTH_TEST);
  glViewport(0, 0, kW, kH);
  std::vector<double> ms;
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    float mvp[16], mv[16];
    matrices(moving ? 0.05f * float(f) : 0.3f, mvp, mv);
    glUniformMatrix4fv(mvp_at, 1, GL_FALSE, mvp);
    glUniformMatrix4fv(mv_at, 1, GL_FALSE, mv);
    glClearColor(0.1f, 0.1f, 0.15f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawElements(GL_TRIANGLES, GLsizei(idata.size()), GL_UNSIGNED_INT, nullptr);
    glFinish();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  if (glGetError() != GL_NO_ERROR) {
    std::fprintf(stderr, "capture bench: GL error\n");
    return 1;
  }
  ms.erase(ms.begin(), ms.begin() + std::min<size_t>(2, ms.size()));
  std::printf("frame_ms %.3f\n", restyle::bench::median(ms));
  OSMesaDestroyContext(ctx);
  return 0;
}

// Runs this binary as the program under env (NAME=VALUE...), returns its frame time (NaN on failure).
double run(const char* self, const std::vector<std::string>& env, int vertices, int frames, const char* camera,
           std::string* log) {
  int fds[2];
  if (pipe(fds) != 0) return NAN;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    close(fds[1]);
    unsetenv("LD_PRELOAD");
    unsetenv("RESTYLE_RECORD");
    // glibc keeps the memory llvmpipe frees every frame instead of giving
    // it back: page faults on a virtual machine swing a frame by several
    // times from run to run otherwise. The same for every configuration.
    setenv("MALLOC_MMAP_THRESHOLD_", "33554432", 1);
    setenv("MALLOC_TRIM_THRESHOLD_", "4000000000", 1);
    setenv("MALLOC_TOP_PAD_", "268435456", 1);
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    const std::string v = std::to_string(vertices), n = std::to_string(frames);
    execl(self, self, "--program", v.c_str(), n.c_str(), camera, static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  std::string out;
  char buf[256];
  for (ssize_t k; (k = read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, size_t(k));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (log) *log += out;
  double ms = NAN;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) std::sscanf(out.c_str(), "frame_ms %lf", &ms);
  return ms;
}

std::string layerNextTo(const char* self) {
  std::string dir = self;
  dir = dir.substr(0, dir.rfind('/') == std::string::npos ? 0 : dir.rfind('/'));
  return (dir.empty() ? std::string(".") : dir) + "/../lib/librestyle.so";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && !std::strcmp(argv[1], "--program"))
    return program(std::atoi(argv[2]), std::atoi(argv[3]), !std::strcmp(argv[4], "moving"));
  std::string layer = layerNextTo(argv[0]);
  int runs = 3, frames = 20;
  std::vector<int> sizes = {100000, 1000000};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--layer")) layer = argv[i + 1];
    else if (!std::strcmp(argv[i], "--runs")) runs = std::max(1, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--frames")) frames = std::max(4, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      for (char* p = argv[i + 1]; *p;) {
        sizes.push_back(int(std::strtol(p, &p, 10)));
        if (*p == ',') ++p;
        else if (*p) break;
      }
    } else {
      std::fprintf(stderr, "usage: %s [--layer PATH] [--runs N] [--frames N] [--sizes N,N...]\n", argv[0]);
      return 2;
    }
  }
  if (access(layer.c_str(), R_OK) != 0) {
    std::fprintf(stderr, "capture bench: no layer at %s (--layer)\n", layer.c_str());
    return 1;
  }
  const std::string preload = "LD_PRELOAD=" + layer;
  const std::vector<std::pair<const char*, std::vector<std::string>>> configs = {
      {"native", {}}, {"passthrough", {preload}}, {"recording", {preload, "RESTYLE_RECORD=1"}}};
  std::printf(
      "| vertices | camera | native ms | passthrough ms | recording ms | passthrough cost (range) | capture cost "
      "(range) |\n");
  std::printf("|---:|---|---:|---:|---:|---:|---:|\n");
  bool failed = false;
  for (int vertices : sizes)
    for (const char* camera : {"moving", "still"}) {
      std::vector<double> ms[3];
      for (int r = 0; r < runs; ++r)
        for (size_t k = 0; k < configs.size(); ++k) {
          std::string log;
          const double t = run(argv[0], configs[k].second, vertices, frames, camera, &log);
          if (std::isnan(t)) {
            std::fprintf(stderr, "capture bench: %s %d %s failed: %s\n", configs[k].first, vertices, camera,
                         log.c_str());
            failed = true;
          } else {
            ms[k].push_back(t);
          }
        }
      // Each run's three back to back: the costs are the medians of the
      // runs' own ratios (the machine's pace drifts between runs), with
      // their range.
      std::vector<double> pass_cost, rec_cost;
      for (size_t r = 0; r < ms[0].size() && r < ms[1].size() && r < ms[2].size(); ++r) {
        pass_cost.push_back(100.0 * (ms[1][r] / ms[0][r] - 1.0));
        rec_cost.push_back(100.0 * (ms[2][r] / ms[0][r] - 1.0));
      }
      auto range = [](const std::vector<double>& v) {
        char text[64];
        if (v.empty()) return std::string("-");
        std::snprintf(text, sizeof text, "%+.1f%% (%+.0f..%+.0f)", restyle::bench::median(v),
                      *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
        return std::string(text);
      };
      std::printf("| %d | %s | %.2f | %.2f | %.2f | %s | %s |\n", vertices, camera, restyle::bench::median(ms[0]),
                  restyle::bench::median(ms[1]), restyle::bench::median(ms[2]), range(pass_cost).c_str(),
                  range(rec_cost).c_str());
      std::fflush(stdout);
    }
  return failed ? 1 : 0;
}
