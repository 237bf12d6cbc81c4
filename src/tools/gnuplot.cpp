#include "tools/gnuplot.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "fss/io.h"

extern char** environ;

namespace fss {

std::string run_gnuplot(const std::filesystem::path& script, const std::filesystem::path& errors) {
  // posix_spawn rather than std::system: std::system ignores SIGINT in the caller while the
  // child runs, and through a shell the child's pid is not ours to stop on an interrupt.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, errors.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::string program = "gnuplot", file = script.string();
  char* argv[] = {program.data(), file.data(), nullptr};
  pid_t pid = 0;
  register_temporary(errors);
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    discard_temporary(errors);
    return fmt::format("cannot start gnuplot: {}", std::strerror(rc));
  }
  set_interrupt_child(pid);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  set_interrupt_child(0);
  std::ifstream in(errors);
  std::stringstream message;
  message << in.rdbuf();
  discard_temporary(errors);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
  if (WIFSIGNALED(status)) return fmt::format("gnuplot killed by signal {}: {}", WTERMSIG(status), message.str());
  return fmt::format("gnuplot exit {}: {}", WEXITSTATUS(status), message.str());
}

}  // namespace fss
