// No heap allocation per frame in the steady state: after a few frames of
// warm-up, Restyler::render (build the Frame through the cache, the GPU
// buffers, the upload, the passes, the readback) allocates nothing, whether
// the frame is unchanged or only its matrices move.
//
// What is counted: every global operator new on the thread that renders
// (this binary replaces them), which is all of our code's allocations (it
// allocates through the C++ library only). Not counted: malloc in C code,
// i.e. the Vulkan loader and lavapipe recording and submitting commands,
// which we cannot change, and other threads (lavapipe's queue thread). The
// device is made without the validation layers, whose checks allocate.
#include <gtest/gtest.h>

#include <dlfcn.h>
#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "scene/rsf.h"
#include "vk/restyler.h"

namespace {

thread_local bool t_armed = false;
thread_local uint64_t t_count = 0;
// RESTYLE_ALLOC_TRACE=1: the stack of every counted allocation on stderr
// (addresses; addr2line or gdb name them), to find where one comes from.
const bool g_trace = std::getenv("RESTYLE_ALLOC_TRACE") != nullptr;

void note() {
  if (!t_armed) return;
  ++t_count;
  if (!g_trace) return;
  t_armed = false;  // backtrace may allocate the first time
  void* frames[24];
  const int n = backtrace(frames, 24);
  (void)!write(2, "allocation:\n", 12);
  backtrace_symbols_fd(frames, n, 2);
  t_armed = true;
}

void* counted(std::size_t n) {
  note();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* countedAligned(std::size_t n, std::size_t align) {
  note();
  void* p = nullptr;
  if (posix_memalign(&p, std::max(align, sizeof(void*)), n ? n : 1) != 0) throw std::bad_alloc();
  return p;
}

}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted(n); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted(n); } catch (...) { return nullptr; }
}
void* operator new(std::size_t n, std::align_val_t a) { return countedAligned(n, std::size_t(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return countedAligned(n, std::size_t(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

namespace vk = restyle::vk;
using restyle::scene::Stream;

// See render_test.cpp: keeps lavapipe loaded for LeakSanitizer.
[[maybe_unused]] void* const kKeepDriver = ::dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);

// Counts this thread's allocations while alive.
struct Counting {
  Counting() {
    t_count = 0;
    t_armed = true;
  }
  ~Counting() { t_armed = false; }
  uint64_t count() const { return t_count; }
};

Stream loadScene(const std::string& name) {
  std::vector<Stream> frames;
  std::string error;
  const std::string path = std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/" + name + ".rsf";
  EXPECT_TRUE(restyle::scene::loadCapture(path, frames, error)) << error;
  return frames.empty() ? Stream{} : frames.back();
}

// The stream with every modelview turned by angle about y (a moving camera).
Stream turned(const Stream& s, float angle) {
  Stream t = s;
  const float c = std::cos(angle), sn = std::sin(angle);
  const float r[16] = {c, 0, -sn, 0, 0, 1, 0, 0, sn, 0, c, 0, 0, 0, 0, 1};
  for (auto& x : t.transforms) {
    std::array<float, 16> m{};
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row)
        for (int k = 0; k < 4; ++k) m[4 * col + row] += r[4 * k + row] * x.modelview[4 * col + k];
    x.modelview = m;
  }
  return t;
}

class SteadyState : public ::testing::TestWithParam<const char*> {
 protected:
  static void SetUpTestSuite() {
    vk::RestylerOptions o;
    // The validation layers (C++) allocate in every Vulkan call they check;
    // the other vk tests run with them on.
    o.device.validate = false;
    auto r = vk::Restyler::create(o);
    ASSERT_TRUE(r) << r.error().str();
    restyler_ = r->release();
  }
  static void TearDownTestSuite() {
    delete restyler_;
    restyler_ = nullptr;
  }
  static vk::Restyler* restyler_;
};
vk::Restyler* SteadyState::restyler_ = nullptr;

TEST_P(SteadyState, RenderAllocatesNothingPerFrame) {
  std::string error;
  ASSERT_TRUE(restyler_->setStyle(GetParam(), error)) << error;
  const Stream still = loadScene("gears");
  // A camera going back and forth between three views: after warm-up
  // every buffer has seen the largest of them.
  const Stream views[3] = {turned(still, 0.2f), turned(still, -0.3f), turned(still, 0.5f)};
  vk::RenderSettings settings;
  settings.width = 96;
  settings.height = 72;
  vk::Pixels pixels;
  vk::FrameTimes times;
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(restyler_->render(still, settings, pixels, &times));
    ASSERT_TRUE(restyler_->render(views[i % 3], settings, pixels, &times));
  }
  uint64_t unchanged = 0, moving = 0;
  for (int i = 0; i < 6; ++i) {
    {
      Counting c;
      ASSERT_TRUE(restyler_->render(still, settings, pixels, &times));
      ASSERT_TRUE(restyler_->render(still, settings, pixels, &times));
      unchanged += c.count();
    }
    Counting c;
    ASSERT_TRUE(restyler_->render(views[i % 3], settings, pixels, &times));
    moving += c.count();
  }
  EXPECT_EQ(unchanged, 0u) << "allocations in 12 unchanged frames";
  EXPECT_EQ(moving, 0u) << "allocations in 6 frames whose matrices moved";
  // The counter counts (the test could fail).
  Counting c;
  auto* p = new std::vector<int>(3);
  delete p;
  EXPECT_GE(c.count(), 2u);
}

INSTANTIATE_TEST_SUITE_P(Styles, SteadyState, ::testing::Values("toon", "passthrough", "colored-pencil", "blueprint"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

}  // namespace
