// `restyle ctl`: talks to a running program's presenter over its control
// socket (intercept/control.h describes the socket and the protocol).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace restyle::cli {

struct CtlOptions {
  int64_t pid = 0;  // 0: the only restyle socket of this user
  double timeout = 20.0;
  std::string style, param, capture, enable;
  std::vector<std::string> values;
  CLI::App *style_cmd = nullptr, *param_cmd = nullptr, *capture_cmd = nullptr, *status_cmd = nullptr,
           *enable_cmd = nullptr;
};

// Adds `ctl` and its commands to app; returns the ctl subcommand.
CLI::App* addCtlCommand(CLI::App& app, CtlOptions& options);

// Sends the request and prints the reply: exit 0 on {"ok":true}, 1 on an
// error reply, 2 on a usage or connection error.
int runCtl(const CtlOptions& options);

}  // namespace restyle::cli
