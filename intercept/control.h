// The control socket: `restyle ctl` talks to a running program's presenter
// through a per-process UNIX stream socket.
//
// Where: $XDG_RUNTIME_DIR/restyle/<pid>.sock, else (no XDG_RUNTIME_DIR, or a
// path too long for a socket) /tmp/restyle-<uid>/<pid>.sock; the directory
// is created 0700 and must be owned by the user, the socket is 0600, and a
// connection from another uid (SO_PEERCRED) gets an error reply and is
// closed. The socket is removed at exit; sockets left by processes that are
// gone are removed by the next server and ignored by ctl.
//
// Protocol: one JSON object per line each way. Requests:
//   {"cmd":"style","name":"toon"}            a built-in name or a style file (absolute path)
//   {"cmd":"param","name":"line_width","value":3.0}   or [r,g,b,a] (1 to 4 numbers)
//   {"cmd":"capture","path":"/abs/x.rsf"}    the next frame's Stream as an .rsf
//   {"cmd":"status"}                         the presenter's status, "pid", "socket"
//   {"cmd":"enable","on":false}              restyle off (the program's own image) or on
// Replies: {"ok":true,...} or {"ok":false,"error":"..."}. A malformed
// request (not JSON, not an object, an unknown cmd or field, a wrong type, a
// missing field, a line over 64 KiB) gets an error reply and changes nothing.
// "style" is checked at once (the name resolves, the file loads: a bad file
// gets its "file:line: message"), applied at the next frame boundary, and
// answered once it is (or with "pending":true when no frame ends within a
// few seconds). "capture" is answered once the file is written. "param" and
// "enable" are answered at once and applied at the next frame.
//
// The server runs on its own thread and never blocks the frame thread: it
// only queues requests (present.h) and reads presentStatus().
#pragma once

#include <sys/types.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

namespace restyle::intercept {

// Starts the server once per process (later calls do nothing). Never
// throws; a failure logs one "restyle:" line and the program goes on
// without a control socket. Called by the presenter when it starts.
void startControlServer() noexcept;

// The socket this process serves, "" when none.
std::string controlSocketPath();

constexpr size_t kControlMaxLine = 64 * 1024;  // longer requests are refused

// The directories control sockets go in, in the order they are tried:
// $XDG_RUNTIME_DIR/restyle (when set to an absolute path), /tmp/restyle-<uid>.
// Header-only: `restyle ctl` uses it too.
inline std::vector<std::string> controlSocketDirs() {
  std::vector<std::string> dirs;
  if (const char* x = std::getenv("XDG_RUNTIME_DIR"); x && x[0] == '/') dirs.push_back(std::string(x) + "/restyle");
  dirs.push_back("/tmp/restyle-" + std::to_string(::getuid()));
  return dirs;
}

}  // namespace restyle::intercept
