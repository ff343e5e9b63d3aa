#include "hinfmc/reports/gnuplot.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "hinfmc/base/errors.hpp"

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
    // The messages go to an unnamed temporary file; where none can be made (a full or
    // read-only /tmp), to /dev/null: the figure is drawn all the same, its failure unexplained.
    messages_ = std::tmpfile();
    if (!messages_) messages_ = std::fopen("/dev/null", "w+");
    if (!messages_) throw std::runtime_error("cannot open a file for gnuplot's messages");
    // Close-on-exec, so that a gnuplot started meanwhile by another thread holds neither end
    // (it would keep this one's input open, and both would wait for an end of file); and
    // above the standard descriptors, which a process started with them closed would reuse.
    const int messages = ::fcntl(::fileno(messages_), F_DUPFD_CLOEXEC, 3);
    int raw[2];
    if (messages < 0 || ::pipe2(raw, O_CLOEXEC) != 0) {
      if (messages >= 0) ::close(messages);
      std::fclose(messages_);
      throw std::runtime_error("cannot create a pipe to gnuplot");
    }
    const int commands[2] = {::fcntl(raw[0], F_DUPFD_CLOEXEC, 3),
                             ::fcntl(raw[1], F_DUPFD_CLOEXEC, 3)};
    ::close(raw[0]);
    ::close(raw[1]);
    // Started without a shell: standard input the pipe, standard output and error the file.
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, commands[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, messages, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, messages, STDERR_FILENO);
    char name[] = "gnuplot";
    char* argv[] = {name, nullptr};
    const int spawned = commands[0] < 0 || commands[1] < 0
                            ? EMFILE
                            : ::posix_spawnp(&pid_, "gnuplot", &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(commands[0]);
    ::close(messages);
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

/// Whether the directory of `stem` takes no more data: no free block, or not writable.
bool storage_refuses(const std::string& stem) {
  std::string dir = std::filesystem::path(stem).parent_path().string();
  if (dir.empty()) dir = ".";
  struct statvfs space {};
  return ::access(dir.c_str(), W_OK) != 0 ||
         (::statvfs(dir.c_str(), &space) == 0 && space.f_bavail == 0);
}

/// Whether `path` holds a whole figure: an SVG ends with its closing tag, a PNG with its IEND
/// chunk.
bool complete_figure(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  char tail[32] = {};
  std::size_t n = 0;
  if (std::fseek(file, -static_cast<long>(sizeof tail), SEEK_END) == 0 ||
      std::fseek(file, 0, SEEK_SET) == 0)
    n = std::fread(tail, 1, sizeof tail, file);
  std::fclose(file);
  const std::string end(tail, n);
  const bool svg = path.size() >= 4 && path.compare(path.size() - 4, 4, ".svg") == 0;
  return svg ? end.find("</svg>") != std::string::npos : end.find("IEND") != std::string::npos;
}

}  // namespace

void plot(const std::string& script, const std::string& stem, int width, int height) {
  const std::string commands = figure_commands(script, stem, width, height);
  GnuplotProcess gnuplot;
  gnuplot.write(commands);
  const int status = gnuplot.finish();
  if (status != 0) {
    const std::string said = gnuplot.last_message();
    const std::string what = "gnuplot failed (status " + std::to_string(status) +
                             ") while drawing " + stem + ".svg and .png" +
                             (said.empty() ? "" : ": " + said);
    // A figure that could not be written (a full disk, a directory made read-only) is the
    // storage's failure (exit 1, named as such); any other is a broken script.
    if (storage_refuses(stem)) throw study::StorageFailure("cannot write a figure: " + what);
    throw std::runtime_error(what);
  }
  // gnuplot does not check its writes: a full disk shows as a file cut short.
  for (const char* suffix : {".svg", ".png"})
    if (!complete_figure(stem + suffix))
      throw study::StorageFailure(
          "cannot write a figure: " + stem + suffix + " is incomplete (" +
          (storage_refuses(stem) ? "the disk is full or read-only" : "gnuplot stopped writing it") +
          ")");
}

}  // namespace hinfmc::reports
