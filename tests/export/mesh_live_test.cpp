// `restyle ctl capture FILE.glb|.ply` on a running program: app_fork_loop
// (OSMesa, a lit cube turning, until killed) under `restyle run --present
// headless`, in a private XDG_RUNTIME_DIR so its control socket is the only
// one; the capture is a mesh the readers load: one object, the cube's 12
// triangles over 8 positions (24 vertices: a normal per face).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>

#include "tests/export/mesh_check.h"

namespace {

namespace fs = std::filesystem;

class LiveCapture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("restyle-mesh-live-" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "run");
    ::chmod((dir_ / "run").c_str(), 0700);
    runtime_ = (dir_ / "run").string();
    pid_ = ::fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      ::setpgid(0, 0);
      ::setenv("XDG_RUNTIME_DIR", runtime_.c_str(), 1);
      const std::string out = (dir_ / "out").string(), img = (dir_ / "img.ppm").string();
      const std::string app = std::string(RESTYLE_BIN_DIR) + "/app_fork_loop";
      ::execl(RESTYLE_BINARY, RESTYLE_BINARY, "run", "--present", "headless", "--style", "passthrough", "--out",
              out.c_str(), "--", app.c_str(), img.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(-pid_, SIGTERM);
      int st = 0;
      for (int i = 0; i < 100 && ::waitpid(pid_, &st, WNOHANG) == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, &st, WNOHANG);
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // restyle ctl capture PATH, retried until the program's socket is up.
  int capture(const std::string& path, std::string& err) {
    const std::string log = (dir_ / "ctl.txt").string();
    const std::string cmd = "XDG_RUNTIME_DIR=" + runtime_ + " " + RESTYLE_BINARY + " ctl capture " + path + " >/dev/null 2>" + log;
    int rc = -1;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < until) {
      const int st = std::system(cmd.c_str());
      rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      err = restyle::exporter::testing::readFile(log);
      if (rc == 0 || rc == 1) break;  // 2: no socket yet
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return rc;
  }
  fs::path dir_;
  std::string runtime_;
  pid_t pid_ = -1;
};

TEST_F(LiveCapture, CtlCaptureWritesALoadableMesh) {
  const std::string glb = (dir_ / "live.glb").string();
  std::string err;
  ASSERT_EQ(capture(glb, err), 0) << err;
  const auto problems = restyle::exporter::testing::validateGltfFile(glb);
  EXPECT_TRUE(problems.empty()) << problems.front();
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &error, &warn, glb)) << error;
  size_t mesh_nodes = 0;
  for (const auto& n : model.nodes) mesh_nodes += n.mesh >= 0;
  EXPECT_EQ(mesh_nodes, 1u);
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  const auto& prim = model.meshes[0].primitives[0];
  EXPECT_EQ(model.accessors[size_t(prim.indices)].count, 36u);
  EXPECT_EQ(model.accessors[size_t(prim.attributes.at("POSITION"))].count, 24u);
  EXPECT_TRUE(prim.attributes.count("NORMAL"));
  EXPECT_EQ(model.cameras.size(), 1u);
  // A mesh the layer cannot write (the path is a directory) is an error
  // reply naming it, exit 1, and the program runs on.
  const std::string blocked = (dir_ / "blocked.ply").string();
  fs::create_directories(blocked);
  EXPECT_EQ(capture(blocked, err), 1);
  EXPECT_NE(err.find(blocked + ": cannot write"), std::string::npos) << err;
  const std::string ply = (dir_ / "live.ply").string();
  ASSERT_EQ(capture(ply, err), 0) << err;
  EXPECT_EQ(restyle::exporter::testing::readFile(ply).rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
}

}  // namespace
