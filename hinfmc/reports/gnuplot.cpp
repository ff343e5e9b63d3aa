#include "hinfmc/reports/gnuplot.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>

extern char** environ;

namespace hinfmc::reports {

std::string gnuplot_string(const std::string& text) {
  static const char* const kVerbatim = " .,:_+-=()/%[]{}^~";
  std::string out = "\"";
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    const bool verbatim = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                          (c >= '0' && c <= '9') || (c != '\0' && std::strchr(kVerbatim, c));
    if (verbatim) {
      out += c;
    } else {
      // gnuplot reads an escape that starts with 0 as up to four octal digits, any other as
      // up to three: a byte below 0100 gets a leading 0, so that no escape can swallow a
      // digit written after it ("\001" then "0" would read as "\0010", a backspace).
      if (byte < 0100)
        out += "\\0";
      else
        out += '\\';
      out += static_cast<char>('0' + (byte >> 6));
      out += static_cast<char>('0' + ((byte >> 3) & 7));
      out += static_cast<char>('0' + (byte & 7));
    }
  }
  return out + "\"";
}

std::string gnuplot_path(const std::string& path) {
  const bool plain = !path.empty() && (path[0] == '/' || path.rfind("./", 0) == 0);
  return gnuplot_string(plain ? path : "./" + path);
}

namespace {

/// gnuplot, reading commands from a pipe, its messages (warnings too) kept in a temporary
/// file rather than on the command's standard output: `--quiet` means quiet, and a failure
/// reports what gnuplot said. If gnuplot is missing or dies early, writing to the pipe raises
/// SIGPIPE, whose default action kills the process without a word (figures are drawn from
/// several threads, so a per-thread mask is not enough); ignoring it process-wide turns that
/// into a failed write, reported through gnuplot's exit status.
class GnuplotProcess {
 public:
  GnuplotProcess() {
    static const bool sigpipe_ignored = (std::signal(SIGPIPE, SIG_IGN), true);
    (void)sigpipe_ignored;
    messages_ = std::tmpfile();
    if (!messages_) throw std::runtime_error("cannot create a file for gnuplot's messages");
    // Close-on-exec, so that a gnuplot started meanwhile by another thread holds neither end
    // (it would keep this one's input open, and both would wait for an end of file).
    ::fcntl(::fileno(messages_), F_SETFD, FD_CLOEXEC);
    int commands[2];
    if (::pipe2(commands, O_CLOEXEC) != 0) {
      std::fclose(messages_);
      throw std::runtime_error("cannot create a pipe to gnuplot");
    }
    // Started without a shell: standard input the pipe, standard output and error the file.
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, commands[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, ::fileno(messages_), STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, ::fileno(messages_), STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, commands[1]);
    char name[] = "gnuplot";
    char* argv[] = {name, nullptr};
    const int spawned = ::posix_spawnp(&pid_, "gnuplot", &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(commands[0]);
    if (spawned != 0) {
      ::close(commands[1]);
      std::fclose(messages_);
      throw std::runtime_error(std::string("cannot start gnuplot (") + std::strerror(spawned) +
                               ")");
    }
    pipe_ = commands[1];
  }
  ~GnuplotProcess() {
    if (pipe_ >= 0) finish();
    std::fclose(messages_);
  }
  GnuplotProcess(const GnuplotProcess&) = delete;
  GnuplotProcess& operator=(const GnuplotProcess&) = delete;

  /// Sends `commands`; a gnuplot that died early shows in finish()'s status.
  void write(const std::string& commands) {
    for (std::size_t sent = 0; sent < commands.size();) {
      const ssize_t n = ::write(pipe_, commands.data() + sent, commands.size() - sent);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return;
      sent += static_cast<std::size_t>(n);
    }
  }
  /// Closes gnuplot's input and waits for it: its exit status as waitpid() gives it.
  int finish() {
    ::close(pipe_);
    pipe_ = -1;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0)
      if (errno != EINTR) return -1;
    return status;
  }
  /// The last line gnuplot printed, without its indentation, or "".
  std::string last_message() const {
    std::rewind(messages_);
    std::string text;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, messages_)) > 0;)
      text.append(buffer, n);
    std::string last;
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      const std::string line = text.substr(start, end - start);
      const std::size_t first = line.find_first_not_of(" \t");
      if (first != std::string::npos) last = line.substr(first);
      start = end + 1;
    }
    return last;
  }

 private:
  pid_t pid_ = -1;
  int pipe_ = -1;
  std::FILE* messages_ = nullptr;
};

/// The figure's commands: the script once per terminal, each pass after `reset` (every
/// setting but terminal and output back to its default), so that one process draws both
/// files exactly as two fresh processes did (tests/reports/gnuplot_test.cpp, byte for
/// byte): starting gnuplot costs about as much as drawing.
std::string figure_commands(const std::string& script, const std::string& stem, int width,
                            int height) {
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  const std::string terminals[2][2] = {
      {"set terminal svg size " + size + " dynamic enhanced font 'Helvetica,12'", ".svg"},
      {"set terminal pngcairo size " + size + " enhanced font 'Helvetica,10'", ".png"}};
  std::string commands;
  for (const auto& terminal : terminals)
    commands += "reset\n" + terminal[0] + "\nset output " + gnuplot_path(stem + terminal[1]) +
                "\n" + script + "\nunset output\n";
  return commands;
}

}  // namespace

void plot(const std::string& script, const std::string& stem, int width, int height) {
  const std::string commands = figure_commands(script, stem, width, height);
  GnuplotProcess gnuplot;
  gnuplot.write(commands);
  const int status = gnuplot.finish();
  if (status != 0) {
    const std::string said = gnuplot.last_message();
    throw std::runtime_error("gnuplot failed (status " + std::to_string(status) +
                             ") while drawing " + stem + ".svg and .png" +
                             (said.empty() ? "" : ": " + said));
  }
}

}  // namespace hinfmc::reports
