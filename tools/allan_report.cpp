// The files of the noise report (host/analysis/noise_report.hpp): written, or run through a
// plotting script.
#include "allan_report.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>

#include "vimu/drivers/text_file.hpp"
#include "vimu/host/vio/vio_files.hpp"

extern char** environ;

namespace vimu::tools {
namespace {

std::string self_directory() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string() : exe.parent_path().string();
}

std::string vio_comment(const host::analysis::VioValue& v) { return (v.identified ? "identified: " : "") + v.note; }

// The VIO files' noise: each value with its comment.
host::vio::ImuNoise vio_files_noise(const host::analysis::VioNoise& n, const std::string& rule) {
  host::vio::ImuNoise out;
  out.gyro_noise_density = {n.gyro_noise_density.value, vio_comment(n.gyro_noise_density)};
  out.gyro_random_walk = {n.gyro_random_walk.value, vio_comment(n.gyro_random_walk)};
  out.accel_noise_density = {n.accel_noise_density.value, vio_comment(n.accel_noise_density)};
  out.accel_random_walk = {n.accel_random_walk.value, vio_comment(n.accel_random_walk)};
  out.rate_hz = n.rate_hz;
  out.comment = rule;
  return out;
}

}  // namespace

void write_report_file(const std::string& path, const std::string& text) {
  if (path == "-") {
    fmt::print("{}", text);
    return;
  }
  drivers::write_text_file(path, text);
}

void write_vio_config_files(const host::io::SeriesInfo& info, const std::vector<host::analysis::ChannelReport>& reports,
                            const ReportFiles& files) {
  if (std::all_of(files.noise_files.begin(), files.noise_files.end(), [](const std::string& path) { return path.empty(); })) return;
  const host::analysis::VioNoise n = host::analysis::vio_noise(reports, info.rate_hz, files.vio);
  const std::string rule = fmt::format(
      "From vimu allan: continuous-time densities, the largest axis of each sensor.\nnoise_density: {}.\n"
      "random_walk: {}.\nA value marked as a bound is not identified.",
      files.vio.density_with_fast_terms ? "the white noise N with the model's fast terms (--vio-noise with-fast)"
                                        : "the white noise N of the reported model (its fast terms beside it)",
      files.vio.covering_walk
          ? fmt::format("the random walk that covers every slow term over 1-{:g} s (--vio-walk covering)", files.vio.horizon_s)
          : "the model's bias random walk K (its other bias terms beside it)");
  const host::vio::ImuNoise noise = vio_files_noise(n, rule);
  for (std::size_t i = 0; i < host::vio::kImuNoiseWriters.size(); ++i) {
    if (!files.noise_files[i].empty()) write_report_file(files.noise_files[i], host::vio::kImuNoiseWriters[i].text(noise));
  }
}

void write_files(const host::io::SeriesInfo& info, const std::vector<host::analysis::ChannelReport>& reports, const ReportFiles& files,
                 const host::analysis::StillRuns& runs) {
  if (!files.csv_dir.empty()) {
    std::filesystem::create_directories(files.csv_dir);
    for (const host::analysis::ChannelReport& r : reports) {
      if (!r.channel.not_analysed.empty()) continue;
      std::string csv = "tau_s,adev,ci_low,ci_high,terms,edf,fit_adev\n";
      for (std::size_t i = 0; i < r.fit.taus.size(); ++i) {
        const auto& t = r.fit.taus[i];
        csv += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{},{:.6g},{:.9g}\n", t.tau_s, std::sqrt(t.avar), std::sqrt(t.avar_low),
                           std::sqrt(t.avar_high), t.terms, t.edf, std::sqrt(r.model.fit_avar[i]));
      }
      write_report_file(files.csv_dir + "/allan_" + r.channel.name + ".csv", csv);
    }
  }
  const std::string json_text = host::analysis::json_report(info, reports, runs, files.vio);
  if (!files.json.empty()) write_report_file(files.json, json_text);
  write_vio_config_files(info, reports, files);
  if (!files.plot.empty()) {
    const std::string json_path = files.plot + ".json";
    write_report_file(json_path, json_text);
    run_plot_script("allan_plot.py", {json_path, files.plot});
    std::filesystem::remove(json_path);
  }
}

void run_plot_script(const std::string& name, const std::vector<std::string>& arguments) {
  std::string script;
  const char* env = name == "allan_plot.py" ? std::getenv("VIMU_PLOT_SCRIPT") : nullptr;
  if (env != nullptr) script = env;
  const std::string installed = self_directory() + "/../share/vimu/" + name;
  for (const std::string& candidate :
       {installed, std::string(VIMU_DATA_DIR) + "/" + name, std::string(VIMU_SOURCE_DIR) + "/tools/" + name}) {
    if (script.empty() && std::filesystem::exists(candidate)) script = candidate;
  }
  if (script.empty()) throw std::runtime_error(name + " not found" + (name == "allan_plot.py" ? " (set VIMU_PLOT_SCRIPT)" : ""));
  std::vector<std::string> args = {std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3", script};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) throw std::runtime_error("cannot run " + args[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("lost the plot process: " + std::string(std::strerror(errno)));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("plotting failed: " + script);
}

void write_reports(const host::io::SeriesInfo& info, const std::vector<host::analysis::ChannelReport>& reports, const ReportFiles& files,
                   std::FILE* table_out, const host::analysis::StillRuns& runs) {
  if (table_out != nullptr) host::analysis::print_table(info, reports, table_out);
  write_files(info, reports, files, runs);
}

}  // namespace vimu::tools
