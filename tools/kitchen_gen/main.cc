// SPDX-License-Identifier: BSD-3-Clause
//
// somkb_gen_kitchen: writes the demo kitchen (data/kitchen.ttl) or a generated
// N-object kitchen KB for benchmarks. See tools/kitchen_gen/README.md.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "kitchen_gen/kitchen_gen.h"

namespace {

int Run(int argc, char** argv) {
  namespace kg = somkb::kitchen_gen;
  CLI::App app{"Write a KnowRob-style semantic map of kitchens as Turtle or N-Triples."};
  bool demo = false;
  std::string out_path;
  std::string format = "turtle";
  kg::GeneratorOptions opts;
  app.add_flag("--demo", demo, "write the fixed demo kitchen (the content of data/kitchen.ttl)");
  app.add_option("--objects,-n", opts.num_objects, "number of objects (individuals with a pose)");
  app.add_option("--perceptions,-p", opts.perceptions_per_object, "perceptions per object");
  app.add_option("--seed,-s", opts.seed, "seed for where small objects move");
  app.add_option("--start-time", opts.start_time, "seconds of the first perception");
  app.add_option("--time-step", opts.time_step, "seconds between perceptions");
  app.add_option("--format,-f", format, "turtle or ntriples")
      ->check(CLI::IsMember({"turtle", "ntriples"}));
  app.add_option("--out,-o", out_path, "output file (default: standard output)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const kg::Format f = format == "ntriples" ? kg::Format::kNTriples : kg::Format::kTurtle;
  opts.format = f;
  somkb::Result<kg::KitchenStats> stats = somkb::InvalidArgumentError("unreachable");
  if (demo) {
    stats = out_path.empty() ? kg::WriteDemoKitchen(std::cout, f)
                             : kg::WriteDemoKitchenFile(out_path, f);
  } else {
    stats = out_path.empty() ? kg::WriteGeneratedKitchen(opts, std::cout)
                             : kg::WriteGeneratedKitchenFile(opts, out_path);
  }
  if (!stats.ok()) {
    std::cerr << "somkb_gen_kitchen: " << stats.status().message() << "\n";
    return 2;
  }
  std::cerr << fmt::format(
      "somkb_gen_kitchen: {} objects, {} perceptions, {} joints, {} trajectories, {} kitchen "
      "module(s), {} triples\n",
      stats->objects, stats->perceptions, stats->joints, stats->trajectories, stats->modules,
      stats->triples);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "somkb_gen_kitchen: " << e.what() << "\n";
    return 2;
  }
}
