// The layer's dispatch and lookups, against the fake libGL (fakegl.c). This
// binary runs with LD_PRELOAD=librestyle.so and the fake first on
// LD_LIBRARY_PATH; it dlopens "libGL.so.1" as GLFW and SDL do.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "scene/rsf.h"

namespace {

using Proc = void (*)();

void* libgl() {
  static void* h = dlopen("libGL.so.1", RTLD_NOW | RTLD_LOCAL);
  return h;
}

std::string objectOf(const void* p) {
  Dl_info info;
  if (!p || !dladdr(p, &info) || !info.dli_fname) return "";
  const char* base = std::strrchr(info.dli_fname, '/');
  return base ? base + 1 : info.dli_fname;
}

std::string fakeLog() {
  auto log = reinterpret_cast<const char* (*)()>(dlsym(libgl(), "fakegl_log"));
  return log ? log() : "";
}
void clearLog() { reinterpret_cast<void (*)()>(dlsym(libgl(), "fakegl_clear"))(); }

bool layerLoaded() {
  std::FILE* maps = std::fopen("/proc/self/maps", "r");
  if (!maps) return false;
  char line[4096];
  bool found = false;
  while (!found && std::fgets(line, sizeof line, maps)) found = std::strstr(line, "/librestyle.so") != nullptr;
  std::fclose(maps);
  return found;
}

class Dispatch : public ::testing::Test {
 protected:
  void SetUp() override {
    // The layer takes itself out of LD_PRELOAD when it loads (children run
    // without it unless followed), so look for it among the loaded objects.
    ASSERT_TRUE(layerLoaded()) << "run under the layer (ctest does)";
    ASSERT_NE(libgl(), nullptr) << dlerror();
    ASSERT_EQ(objectOf(dlsym(libgl(), "fakegl_log")), "libGL.so.1");
    clearLog();
  }
};

TEST_F(Dispatch, DlsymHandsOutHooksForHookedNamesAndRealPointersOtherwise) {
  EXPECT_EQ(objectOf(dlsym(libgl(), "glVertex3f")), "librestyle.so");
  EXPECT_EQ(objectOf(dlsym(libgl(), "glXSwapBuffers")), "librestyle.so");
  EXPECT_EQ(objectOf(dlsym(libgl(), "glXGetProcAddressARB")), "librestyle.so");
  // Not hooked: the real pointer, untouched.
  EXPECT_EQ(objectOf(dlsym(libgl(), "glFlush")), "libGL.so.1");
  EXPECT_EQ(dlsym(libgl(), "glFlush"), dlsym(libgl(), "glFlush"));
  EXPECT_EQ(objectOf(dlsym(libgl(), "glClear")), "librestyle.so");  // hooked: the frame's clear colour
  // A name the fake lacks stays null, though the layer exports one.
  EXPECT_EQ(dlsym(libgl(), "glDrawArrays"), nullptr);
  // Not a GL name: plain dlsym.
  EXPECT_EQ(objectOf(dlsym(libgl(), "fakegl_clear")), "libGL.so.1");
}

TEST_F(Dispatch, GetProcAddressHandsOutHooksAndPassesUnknownNames) {
  auto gpa = reinterpret_cast<Proc (*)(const unsigned char*)>(dlsym(libgl(), "glXGetProcAddressARB"));
  ASSERT_NE(gpa, nullptr);
  EXPECT_EQ(objectOf(reinterpret_cast<void*>(gpa(reinterpret_cast<const unsigned char*>("glBegin")))), "librestyle.so");
  // An alias of a hooked command gets our export too.
  EXPECT_EQ(objectOf(reinterpret_cast<void*>(gpa(reinterpret_cast<const unsigned char*>("glActiveTextureARB")))),
            "librestyle.so");
  // Not in the registry, or not hooked: exactly what the driver returned.
  const Proc fake_only = gpa(reinterpret_cast<const unsigned char*>("glRestyleFakeOnly"));
  EXPECT_EQ(reinterpret_cast<void*>(fake_only), dlsym(libgl(), "glRestyleFakeOnly"));
  EXPECT_EQ(objectOf(reinterpret_cast<void*>(gpa(reinterpret_cast<const unsigned char*>("glFlush")))), "libGL.so.1");
  EXPECT_EQ(gpa(reinterpret_cast<const unsigned char*>("glNoSuchCommand")), nullptr);
}

TEST_F(Dispatch, HooksForwardEveryCallOnceWithItsArguments) {
  auto begin = reinterpret_cast<void (*)(unsigned)>(dlsym(libgl(), "glBegin"));
  auto vertex = reinterpret_cast<void (*)(float, float, float)>(dlsym(libgl(), "glVertex3f"));
  auto end = reinterpret_cast<void (*)()>(dlsym(libgl(), "glEnd"));
  auto error = reinterpret_cast<unsigned (*)()>(dlsym(libgl(), "glGetError"));
  auto active_arb = reinterpret_cast<void (*)(unsigned)>(dlsym(libgl(), "glActiveTextureARB"));
  auto clear = reinterpret_cast<void (*)(unsigned)>(dlsym(libgl(), "glClear"));
  begin(4);
  vertex(1.5f, -2, 3);
  end();
  active_arb(0x84C1);
  clear(0x4100);
  EXPECT_EQ(error(), 0x0502u) << "results pass through unchanged";
  EXPECT_EQ(fakeLog(), "glBegin 4\nglVertex3f 1.5 -2 3\nglEnd\nglActiveTexture 0x84c1\nglClear 0x4100\nglGetError\n");
}

TEST_F(Dispatch, RtldNextFromTheProgramFindsTheLayerFirst) {
  // The layer is preloaded, so it is "next" after the executable.
  EXPECT_EQ(objectOf(dlsym(RTLD_NEXT, "glXSwapBuffers")), "librestyle.so");
  EXPECT_EQ(dlsym(RTLD_NEXT, "restyle_no_such_symbol"), nullptr);
}

TEST_F(Dispatch, CapturesThroughTheFake) {
  // RESTYLE_CAPTURE is set by ctest for this test binary; a frame drawn
  // through dlsym'd pointers ends at glXSwapBuffers.
  const char* out = std::getenv("FAKEGL_CAPTURE_PATH");
  ASSERT_NE(out, nullptr);
  auto make_current = reinterpret_cast<int (*)(void*, unsigned long, void*)>(dlsym(libgl(), "glXMakeCurrent"));
  auto begin = reinterpret_cast<void (*)(unsigned)>(dlsym(libgl(), "glBegin"));
  auto vertex = reinterpret_cast<void (*)(float, float, float)>(dlsym(libgl(), "glVertex3f"));
  auto end = reinterpret_cast<void (*)()>(dlsym(libgl(), "glEnd"));
  auto swap = reinterpret_cast<void (*)(void*, unsigned long)>(dlsym(libgl(), "glXSwapBuffers"));
  int fake_context;
  ASSERT_EQ(make_current(nullptr, 42, &fake_context), 1);
  begin(4);
  vertex(0, 0, 0);
  vertex(1, 0, 0);
  vertex(0, 1, 0);
  end();
  swap(nullptr, 42);
  // The first make-current reads the drawable's size, nothing else.
  EXPECT_NE(fakeLog().find("glGetIntegerv 0xba2\n"), std::string::npos);
  EXPECT_EQ(fakeLog().find("glVertex3f 0 0 0\nglVertex3f 1 0 0\nglVertex3f 0 1 0\nglEnd\nglXSwapBuffers 42\n") ==
                std::string::npos,
            false);
  std::vector<restyle::scene::Stream> frames;
  std::string error;
  ASSERT_TRUE(restyle::scene::loadCapture(out, frames, error)) << error;  // RESTYLE_FRAMES=1: written at the swap
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(frames[0].batches.size(), 1u);
  EXPECT_EQ(frames[0].batches[0].index_count, 3u);
  EXPECT_EQ(frames[0].transforms[0].viewport, (std::array<int32_t, 4>{0, 0, 320, 200}));
}

}  // namespace
