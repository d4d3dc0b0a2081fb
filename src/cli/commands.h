// SPDX-License-Identifier: BSD-3-Clause
//
// The somkb command line is one CLI11 app; each module's commands live in
// their own file and register themselves here. A subcommand's callback sets
// `CliContext::run`, which main() calls after parsing.
//
// Exit codes, for every command: 0 success (a query with a solution),
// 1 a query with no solution / a goal that failed, 2 an error (one line on
// stderr saying what went wrong and what to do).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "somkb/config.h"
#if SOMKB_HAVE_MAPPING
#include "somkb/server/kb_backend.h"
#endif

namespace somkb::cli {

struct CliContext {
  std::string kb_path;       // --kb FILE.db; empty when not given
  bool quiet = false;        // --quiet: no progress output
  std::function<int()> run;  // the chosen command's body
};

// Prints "somkb: <message>" on stderr and returns exit code 2.
int Fail(const std::string& message);

void RegisterStoreCommands(CLI::App& app, CliContext& ctx);        // load, export, stats
void RegisterPrologCommand(CLI::App& app, CliContext& ctx);        // prolog
void RegisterQueryCommand(CLI::App& app, CliContext& ctx);         // query
void RegisterServerCommands(CLI::App& app, CliContext& ctx);       // serve, ask, tell, repl
void RegisterSimulateCommand(CLI::App& app, CliContext& ctx);      // simulate (mapping builds only)
void RegisterImportCommand(CLI::App& app, CliContext& ctx);        // import (mapping builds only)
void RegisterMeshCommand(CLI::App& app, CliContext& ctx);          // mesh (mapping builds only)
void RegisterEvaluateCommand(CLI::App& app, CliContext& ctx);      // evaluate (mapping builds only)
void RegisterArticulationCommand(CLI::App& app, CliContext& ctx);  // articulation (mapping builds)
// `somkb --kb DB observe-opening EPISODE_DIR`: one opening episode into the map.
void RegisterObserveOpeningCommand(CLI::App& app, CliContext& ctx);
void RegisterCogmapCommands(CLI::App& app, CliContext& ctx);  // cogmap simulate, cogmap run
#if SOMKB_HAVE_MAPPING
// The server's import op: `somkb import`'s own code run in the server (import_command.cc).
server::KbBackend::Importer MakeServerImporter();
#endif

}  // namespace somkb::cli
