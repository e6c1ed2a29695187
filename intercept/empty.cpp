#include "intercept/empty.h"

#include "intercept/log.h"

namespace restyle::intercept {

namespace {
constexpr uint32_t kNoGeometry = 1u << 31;
}

std::string EmptyFrames::check(const scene::Stream& s) {
  std::string why = scene::emptyReason(s);
  if (!why.empty()) ++count_;
  const auto frame = static_cast<unsigned long long>(s.frame);
  const char* outcome = why.empty() ? "; the frame is styled without them"
                                    : "; nothing of the frame is drawn over the program, which is seen as it drew it";
  for (uint32_t r = 0; r < scene::kNotCapturedCount; ++r) {
    const uint32_t n = s.not_captured.draws[r];
    if (!n || (logged_ & (1u << r))) continue;
    logged_ |= 1u << r;
    log("frame %llu: %u %s were not captured%s", frame, n, scene::notCapturedDescription(scene::NotCaptured(r)),
        outcome);
  }
  if (s.vertexCount() == 0 && s.not_captured.total() == 0 && !(logged_ & kNoGeometry)) {
    logged_ |= kNoGeometry;
    log("frame %llu: no geometry recorded; the program is seen as it drew it while frames have none", frame);
  }
  return why;
}

}  // namespace restyle::intercept
