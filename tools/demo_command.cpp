// vimu demo: the main job in one command, no root or vcan: an emulated IMU (course profile
// and trajectory) streams over a pty in real time to `vimu host`, which verifies, logs,
// integrates and watches the noise live; at the end it says where everything is.
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "options/cli.hpp"
#include "commands.hpp"

namespace vimu::tools {
namespace {

struct DemoSettings {
  double duration_s = 30;
  std::string out_dir = "vimu-demo";
  std::uint64_t seed = 1;
};

std::string self_path() {
  char buffer[4096];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  if (n <= 0) throw std::runtime_error("cannot find the vimu program (/proc/self/exe)");
  return std::string(buffer, static_cast<std::size_t>(n));
}

// Starts `args`; with `stdout_pipe` the child's stdout is returned as a FILE*. The child gets
// SIGTERM when demo dies, however it dies (PR_SET_PDEATHSIG): a killed demo must not leave
// emulators on a pty until their --duration ends. fork + exec, since posix_spawn cannot set
// it; the child only makes async-signal-safe calls, and reports a failed exec through a
// close-on-exec pipe.
pid_t spawn(const std::vector<std::string>& args, std::FILE** stdout_pipe, const std::string& stderr_file) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int out_fds[2] = {-1, -1}, exec_fds[2] = {-1, -1};
  if (stdout_pipe != nullptr && pipe2(out_fds, O_CLOEXEC) != 0) throw std::runtime_error("cannot create a pipe");
  if (pipe2(exec_fds, O_CLOEXEC) != 0) throw std::runtime_error("cannot create a pipe");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start " + args[0]);
  if (pid == 0) {
    int error = 0;
    if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) _exit(127);  // (demo already gone)
    if (stdout_pipe != nullptr && dup2(out_fds[1], STDOUT_FILENO) < 0) error = errno;
    if (error == 0 && !stderr_file.empty()) {
      const int fd = open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0 || dup2(fd, STDERR_FILENO) < 0) error = errno;
    }
    if (error == 0) execv(argv[0], argv.data());
    if (error == 0) error = errno;
    (void)!write(exec_fds[1], &error, sizeof error);
    _exit(127);
  }
  close(exec_fds[1]);
  int child_error = 0;
  ssize_t got = 0;
  while ((got = read(exec_fds[0], &child_error, sizeof child_error)) < 0 && errno == EINTR) {
  }
  close(exec_fds[0]);
  if (stdout_pipe != nullptr) close(out_fds[1]);
  if (got > 0) {
    waitpid(pid, nullptr, 0);
    if (stdout_pipe != nullptr) close(out_fds[0]);
    throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(child_error));
  }
  if (stdout_pipe != nullptr) *stdout_pipe = fdopen(out_fds[0], "r");
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run_demo(const DemoSettings& settings) {
  const std::string vimu = self_path();
  const std::string out = settings.out_dir;
  std::filesystem::create_directories(out);
  const std::string duration = fmt::format("{}", settings.duration_s), seed = std::to_string(settings.seed);
  // The noise-free truth first (same seed and settings: the same trajectory), so that the
  // host can start its integration from the true initial state.
  if (wait_for(spawn({vimu, "emulate", "--fast", "--motion", "course", "--duration", duration, "--seed", seed, "--truth",
                      out + "/truth.csv", "--link", "candump:/dev/null"},
                     nullptr, out + "/truth.log")) != 0) {
    throw std::runtime_error("the emulator failed; see " + out + "/truth.log");
  }
  std::FILE* emulator_out = nullptr;
  const pid_t emulator = spawn({vimu, "emulate", "--link", "pty", "--motion", "course", "--duration", duration, "--seed", seed,
                                "--report-json", out + "/emulator.json"},
                               &emulator_out, out + "/emulator.log");
  char line[256] = {};
  if (emulator_out == nullptr || std::fgets(line, sizeof line, emulator_out) == nullptr) {
    throw std::runtime_error("the emulator did not start; see " + out + "/emulator.log");
  }
  std::string pty = line;
  pty = pty.substr(pty.find(' ') + 1);
  while (!pty.empty() && (pty.back() == '\n' || pty.back() == '\r')) pty.pop_back();
  fmt::print(stderr, "vimu demo: emulator (course profile and trajectory, 200 Hz, {} s) on {}; host receiving:\n\n", settings.duration_s,
             pty);
  // The demo owns its folder: a rerun replaces the last run's session.
  const pid_t host = spawn(
      {vimu, "host", "--link", "serial:" + pty, "--exit-on-hangup", "--force", "--log-dir", out + "/host", "--status",
       out + "/host/status.jsonl", "--initial-state", out + "/truth.csv", "--reference", out + "/truth.csv", "--plot", "--refit", "5"},
      nullptr, "");
  const int host_status = wait_for(host);
  const int emulator_status = wait_for(emulator);
  std::fclose(emulator_out);
  if (host_status != 0 || emulator_status != 0) {
    throw std::runtime_error(fmt::format("host exited {}, emulator {}; see {}/emulator.log", host_status, emulator_status, out));
  }
  fmt::print(stderr,
             "\nvimu demo: done. In {0}/:\n"
             "  host/imu0.csv          the samples as received (EuRoC imu0 CSV: ns, rad/s, m/s^2)\n"
             "  host/frames.log        every raw frame (candump -L; replay with canplayer or vimu host --link candump:FILE)\n"
             "  host/trajectory0.tum   the strapdown-integrated trajectory (TUM), started from the true initial state\n"
             "  host/truth0.tum        the truth at trajectory0.tum's host-clock stamps; score the run with\n"
             "                         evo_ape tum {0}/host/truth0.tum {0}/host/trajectory0.tum\n"
             "  host/imu0.yaml         Kalibr imu.yaml from the online noise estimate (of the residual against the truth:\n"
             "                         the course never stands still)\n"
             "  host/allan0.png        Allan deviation with intervals and the fitted model\n"
             "  host/trajectory0.png   integrated trajectory against the truth (the course gyro is noisy: it drifts)\n"
             "  host/status.jsonl      the once-a-second status stream\n"
             "  truth.csv              the noise-free truth on the sensor clock (EuRoC state CSV); emulator.json the emulator's counts\n",
             out);
  return kExitOk;
}

}  // namespace

Command add_demo_command(cli::App& app) {
  auto settings = std::make_shared<DemoSettings>();
  cli::App* command = app.add_subcommand(
      "demo", "The main job: an emulated IMU streams over a pty to vimu host (live view, logs, Kalibr yaml, plots); no root");
  add_number_option(*command, "--duration", settings->duration_s, "seconds", {3.0, 3600.0})->capture_default_str();
  command->add_option("--out", settings->out_dir, "output folder")->capture_default_str();
  add_number_option(*command, "--seed", settings->seed, "random seed", {std::uint64_t{0}, std::numeric_limits<std::uint64_t>::max()})
      ->capture_default_str();
  return {command, [settings] { return run_demo(*settings); }};
}

}  // namespace vimu::tools
