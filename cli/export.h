// `restyle export`: a captured frame as a mesh file (export/mesh.h) or as
// vector art in a style (export/vector.h), chosen by the output's extension.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "export/export.h"

namespace restyle::cli {

struct ExportCommandOptions {
  std::string input, output, space = "object";
  std::string size;  // vector art: WxH in pixels (points); empty: the program's window
  exporter::ExportOptions exp;
};

// Adds `export` to app; returns the subcommand.
CLI::App* addExportCommand(CLI::App& app, ExportCommandOptions& options);

// Loads the capture and writes options.output: exit 0, 1 when the file
// cannot be written, 2 on a usage error or an unreadable capture.
int runExport(ExportCommandOptions& options);

}  // namespace restyle::cli
