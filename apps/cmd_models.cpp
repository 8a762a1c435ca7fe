// `lspbd models`: the model kinds `lspbd train --model-type`, task files and `lspbd lasa --methods` accept.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "lspbd/motion/registry.hpp"

namespace lspbd::cli {

void add_models_command(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("models", "List the model kinds (name, order, stable or not, description)");
  set_example(cmd, "lspbd models --json");
  cmd->add_flag("--json", *json, "as a JSON array of {name, order, stable, learner, description}");
  cmd->callback([json] {
    if (*json) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& k : model_kinds())
        out.push_back({{"name", k.name},
                       {"order", order_name(k.type)},
                       {"stable", k.stable},
                       {"learner", k.learner},
                       {"description", k.description}});
      std::cout << out.dump(1) << "\n";
      return;
    }
    for (const auto& k : model_kinds())
      std::cout << k.name << std::string(k.name.size() < 12 ? 12 - k.name.size() : 1, ' ') << order_name(k.type)
                << std::string(14 - std::string(order_name(k.type)).size(), ' ')
                << (k.stable ? "stable    " : "-         ") << k.description << "\n";
  });
}

}  // namespace lspbd::cli
