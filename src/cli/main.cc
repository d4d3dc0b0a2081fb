// SPDX-License-Identifier: BSD-3-Clause
//
// somkb: the command-line front end (see commands.h for the exit codes).
#include <cstdio>
#include <exception>
#include <iostream>

#include "cli/commands.h"
#include "somkb/config.h"
#ifdef SOMKB_CLI_HAVE_COGMAP
#include "somkb/cogmap/cogmap_kb.h"
#endif
#if SOMKB_HAVE_MAPPING
#include "somkb/mapping/articulation_kb.h"
#endif

namespace somkb::cli {

int Fail(const std::string& message) {
  std::fprintf(stderr, "somkb: %s\n", message.c_str());
  return 2;
}

}  // namespace somkb::cli

int main(int argc, char** argv) {
  using somkb::cli::CliContext;
  CLI::App app{"somkb: a Semantic Object Map knowledge base with an embedded reasoner"};
  app.set_version_flag("--version", SOMKB_VERSION);
  app.require_subcommand(0, 1);
  CliContext ctx;
  app.add_option("--kb", ctx.kb_path, "Knowledge-base file (SQLite), created when missing");
  app.add_flag("-q,--quiet", ctx.quiet, "No progress output (for scripts)");

  somkb::cli::RegisterStoreCommands(app, ctx);
  somkb::cli::RegisterPrologCommand(app, ctx);
  somkb::cli::RegisterQueryCommand(app, ctx);
  somkb::cli::RegisterServerCommands(app, ctx);
#ifdef SOMKB_CLI_HAVE_COGMAP
  somkb::cli::RegisterCogmapCommands(app, ctx);
  // place_category/3, recognised_place/3, doors_between/3, objects_in_place/2, place_of/2.
  if (const somkb::Status st = somkb::cogmap::RegisterCogmapExtension(); !st.ok())
    return somkb::cli::Fail("cogmap extension: " + st.message());
#endif
#if SOMKB_HAVE_MAPPING
  somkb::cli::RegisterSimulateCommand(app, ctx);
  somkb::cli::RegisterImportCommand(app, ctx);
  somkb::cli::RegisterMeshCommand(app, ctx);
  somkb::cli::RegisterEvaluateCommand(app, ctx);
  somkb::cli::RegisterArticulationCommand(app, ctx);
  somkb::cli::RegisterObserveOpeningCommand(app, ctx);
  // articulation_model/2 and opening_pose/3 in every KB this process opens.
  if (const somkb::Status st = somkb::mapping::RegisterArticulationExtension(); !st.ok())
    return somkb::cli::Fail("articulation extension: " + st.message());
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "somkb: %s\nRun 'somkb --help' for the commands and their options.\n",
                 e.what());
    return 2;
  }
  if (!ctx.run) {
    std::cout << app.help();
    return 2;
  }
  try {
    return ctx.run();
  } catch (const std::bad_alloc&) {
    return somkb::cli::Fail("out of memory; try a smaller input or raise the memory limit");
  } catch (const std::exception& e) {
    return somkb::cli::Fail(std::string("internal error: ") + e.what() +
                            "; please report it with the command that caused it");
  }
}
