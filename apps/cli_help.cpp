// The CLI's help for a new user (commands.hpp): suggestions for mistyped commands and options, the example
// of each command's --help, and the bash completion script, all read off the CLI11 tree itself.
#include <algorithm>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"

namespace lspbd::cli {
namespace {

// Optimal string alignment distance: Levenshtein plus adjacent transpositions ("trian" -> "train" is 1).
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// The candidates close to `typed`: within 2 edits (and fewer than half its letters), or starting with it.
std::vector<std::string> nearest(const std::string& typed, const std::vector<std::string>& candidates) {
  std::vector<std::pair<size_t, std::string>> scored;
  for (const auto& c : candidates) {
    const size_t d = edit_distance(typed, c);
    const bool prefix = typed.size() >= 3 && c.rfind(typed, 0) == 0;
    if ((d <= 2 && 2 * d < typed.size()) || prefix) scored.emplace_back(prefix ? 0 : d, c);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (size_t k = 0; k < scored.size() && k < 3; ++k) out.push_back(scored[k].second);
  return out;
}

std::string did_you_mean(const std::vector<std::string>& names) {
  if (names.empty()) return "";
  std::string s = " Did you mean ";
  for (size_t k = 0; k < names.size(); ++k)
    s += (k ? (k + 1 == names.size() ? " or " : ", ") : "") + ("'" + names[k] + "'");
  return s + "?";
}

std::vector<const CLI::App*> commands(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); });
}

std::vector<std::string> long_names(const CLI::App& cmd) {
  std::vector<std::string> out;
  for (const CLI::Option* o : cmd.get_options())
    for (const auto& n : o->get_lnames()) out.push_back("--" + n);
  return out;
}

std::string command_path(const CLI::App* cmd) {
  std::string path;
  for (const CLI::App* c = cmd; c; c = c->get_parent())
    path = (c->get_parent() ? c->get_name() : "lspbd") + (path.empty() ? "" : " " + path);
  return path;
}

}  // namespace

std::string check_names(const CLI::App& app, int argc, const char* const* argv) {
  const CLI::App* cmd = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string tok = argv[i];
    if (tok == "--") break;
    if (tok.size() > 2 && tok.rfind("--", 0) == 0) {
      const std::string name = tok.substr(0, tok.find('='));
      const CLI::Option* o = cmd->get_option_no_throw(name);
      if (!o) {
        return "unknown option '" + name + "' of '" + command_path(cmd) + "'." +
               did_you_mean(nearest(name, long_names(*cmd))) + " (" + command_path(cmd) + " --help lists its options)";
      }
      if (tok.find('=') == std::string::npos && o->get_items_expected_min() > 0) ++i;  // its value
      continue;
    }
    if (tok.size() == 2 && tok[0] == '-' && tok[1] != '-') {
      const CLI::Option* o = cmd->get_option_no_throw(tok);
      if (o && o->get_items_expected_min() > 0) ++i;
      continue;
    }
    if (!tok.empty() && tok[0] == '-') continue;  // a negative number or a short-option cluster: CLI11's
    const std::vector<const CLI::App*> subs = commands(*cmd);
    const auto it = std::find_if(subs.begin(), subs.end(), [&](const CLI::App* s) { return s->check_name(tok); });
    if (it != subs.end()) {
      cmd = *it;
      continue;
    }
    if (!subs.empty() && cmd->get_require_subcommand_min() > 0) {
      const std::string prefix = cmd == &app ? "" : command_path(cmd).substr(6) + " ";  // "lssvm " of lssvm fitt
      std::vector<std::string> names;
      for (const CLI::App* s : subs) names.push_back(prefix + s->get_name());
      return "unknown command '" + prefix + tok + "'." + did_you_mean(nearest(prefix + tok, names)) + " (" +
             command_path(cmd) + " --help lists the commands)";
    }
  }
  return "";
}

void set_example(CLI::App* cmd, const std::string& example) { cmd->footer("\nExample:\n  " + example + "\n"); }

std::string bash_completion(const CLI::App& app) {
  // One case per command path: the words after "lspbd" up to the cursor, minus options and their values, name it.
  std::ostringstream s;
  s << "# bash completion for lspbd (lspbd completion bash > /etc/bash_completion.d/lspbd, or source it)\n"
    << "_lspbd() {\n"
    << "  local cur=${COMP_WORDS[COMP_CWORD]} path=\"\" w i\n"
    << "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
    << "    w=${COMP_WORDS[i]}\n"
    << "    [[ $w == -* ]] && continue\n"
    << "    case \"$path $w\" in\n";
  std::vector<std::pair<std::string, const CLI::App*>> all{{"", &app}};
  for (size_t k = 0; k < all.size(); ++k)
    for (const CLI::App* sub : commands(*all[k].second)) all.emplace_back(all[k].first + " " + sub->get_name(), sub);
  for (size_t k = 1; k < all.size(); ++k) s << "      \"" << all[k].first << "\") path=\"" << all[k].first << "\" ;;\n";
  s << "    esac\n"
    << "  done\n"
    << "  local words\n"
    << "  case \"$path\" in\n";
  for (const auto& [path, cmd] : all) {
    std::string words;
    for (const CLI::App* sub : commands(*cmd)) words += sub->get_name() + " ";
    for (const auto& n : long_names(*cmd)) words += n + " ";
    s << "    \"" << path << "\") words=\"" << words << "\" ;;\n";
  }
  s << "  esac\n"
    << "  if [[ $cur == -* || $COMP_CWORD -eq 1 || ${COMP_WORDS[COMP_CWORD-1]} != -* ]]; then\n"
    << "    COMPREPLY=($(compgen -W \"$words\" -- \"$cur\"))\n"
    << "  fi\n"
    << "  [[ ${#COMPREPLY[@]} -eq 0 ]] && COMPREPLY=($(compgen -f -- \"$cur\"))\n"
    << "  return 0\n"
    << "}\n"
    << "complete -o filenames -F _lspbd lspbd\n";
  return s.str();
}

void add_completion_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("completion", "Print the bash completion script (commands and options)");
  auto shell = std::make_shared<std::string>("bash");
  cmd->add_option("shell", *shell, "the shell (bash)")->check(CLI::IsMember({"bash"}));
  set_example(cmd, "source <(lspbd completion bash)");
  const CLI::App* root = &app;
  cmd->callback([root, shell] { std::cout << bash_completion(*root); });  // shell: keeps the option's target alive
}

}  // namespace lspbd::cli
