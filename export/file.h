// Writing an export file whole or not at all: the bytes go to
// PATH.tmp.PID and are renamed to PATH once written and flushed, so a
// failed or interrupted export never leaves half a file at PATH (as
// scene::CaptureWriter does for captures).
#pragma once

#include <string>
#include <string_view>

namespace restyle::exporter {

// Writes data to path; false with "PATH: reason" in error.
bool writeFileAtomic(const std::string& path, std::string_view data, std::string& error);

}  // namespace restyle::exporter
