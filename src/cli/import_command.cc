// SPDX-License-Identifier: BSD-3-Clause
#include "cli/commands.h"

namespace somkb::cli {

void RegisterImportCommand(CLI::App& /*app*/, CliContext& /*ctx*/) {}

}  // namespace somkb::cli
