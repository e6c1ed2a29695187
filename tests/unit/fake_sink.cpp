// The process-wide side of the layer (layer.h), replaced for unit tests of
// the mirror: frames go to a vector the test reads.
#include "tests/unit/fake_sink.h"

#include <cstdarg>
#include <cstdio>

namespace restyle::intercept {

namespace {
Config g_config = [] {
  Config c;
  c.record = true;
  return c;
}();
}  // namespace

std::vector<scene::Stream>& fakeFrames() {
  static std::vector<scene::Stream> frames;
  return frames;
}
Config& fakeConfig() { return g_config; }
bool g_fake_recording = true;

void log(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  std::fputs("restyle: ", stderr);
  std::vfprintf(stderr, fmt, ap);
  std::fputc('\n', stderr);
  va_end(ap);
}
const Config& config() { return g_config; }
bool recording() { return g_fake_recording; }
Context* recordingContext() { return nullptr; }
void contextCreated(const void*, const void*) {}
void contextDestroyed(const void*) {}
void contextMadeCurrent(const void*, Context::Api, bool) {}
void submitFrame(scene::Stream& stream, bool dropped) {
  if (!dropped) fakeFrames().push_back(stream);
}
void swapEndedNoFrame() {}
bool finishEndsFrame(const Context&) { return true; }
void internalError(const char*) noexcept {}

}  // namespace restyle::intercept
