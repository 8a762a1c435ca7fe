// --figures: the commands' figures through the build tree's Python package (python3 -m lspbd.plot).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "lspbd/core/error.hpp"

extern char** environ;

namespace lspbd::cli {

std::string run_plot(const std::string& kind, const std::filesystem::path& out) {
  std::string path = LSPBD_BUILD_PYTHON_PATH;
  if (const char* p = std::getenv("PYTHONPATH"); p && *p) path += std::string(":") + p;
  ::setenv("PYTHONPATH", path.c_str(), 1);
  const std::string python = LSPBD_PYTHON, dir = out.string();
  const char* argv[] = {python.c_str(), "-m", "lspbd.plot", kind.c_str(), dir.c_str(), nullptr};
  std::cout.flush();
  // The module lists the files it wrote on stdout; the command says where they are instead.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, python.c_str(), &actions, nullptr, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return "cannot run " + python;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return python + " -m lspbd.plot " + kind + " failed (is matplotlib installed? scripts/install-deps installs it)";
  return {};
}

void check_figures_mode(const std::string& mode) {
  if (mode != "auto" && mode != "on" && mode != "off")
    throw InvalidArgument("--figures: expected auto, on or off, got '" + mode + "'");
}

void make_figures(const std::string& mode, const std::string& kind, const std::filesystem::path& out) {
  if (mode == "off") return;
  const std::string why = run_plot(kind, out);
  if (why.empty())
    std::cout << "figures: " << (out / "figures").string() << "\n";
  else if (mode == "on")
    throw InvalidArgument("--figures on: " + why);
  else
    std::cout << "figures skipped: " << why << "\n";
}

}  // namespace lspbd::cli
