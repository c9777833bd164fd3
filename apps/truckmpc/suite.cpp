// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "truckmpc/common/data_path.hpp"
#include "truckmpc/io/suite.hpp"

namespace truckmpc::app {

Command addSuiteCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "suite", "Run every experiment of the thesis and write results.json and report.md");
  auto out = std::make_shared<std::string>("results");
  auto no_plots = std::make_shared<bool>(false);
  auto scenarios = std::make_shared<std::string>();
  sub->add_option("--out", *out, "output folder")->capture_default_str();
  sub->add_option("--scenarios", *scenarios,
                  "folder of the scenario files (default: the shipped scenarios/)");
  sub->add_flag("--no-plots", *no_plots, "do not draw the per-run plots");
  return {sub, [out, no_plots, scenarios]() {
            io::SuiteOptions o;
            o.scenarios_dir = scenarios->empty() ? dataPath("scenarios") : *scenarios;
            o.out_dir = *out;
            o.plots = !*no_plots;
            o.progress = [](const std::string& line) { std::cerr << line << "\n"; };
            io::runSuite(o);
            std::cout << "wrote " << *out << "/results.json and " << *out << "/report.md\n";
            return 0;
          }};
}

}  // namespace truckmpc::app
