// The layer's log: one line per message, prefixed "restyle: ", written with a
// single write(2) to stderr or to the file named by RESTYLE_LOG.
#pragma once

namespace restyle::intercept {

void log(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace restyle::intercept
