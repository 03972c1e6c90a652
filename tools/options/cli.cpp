// The one translation unit of the tools that includes CLI11 (see cli.hpp).
#include "options/cli.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

namespace vimu::tools::cli {

struct Store {
  std::deque<App> apps;
  std::deque<Option> options;
  Option* keep(CLI::Option* option) { return &options.emplace_back(option); }
};

Option* Option::check(TextCheck check) {
  option_->check(std::move(check));
  return this;
}
Option* Option::transform(TextTransform transform) {
  option_->transform(CLI::Validator(std::move(transform), ""));
  return this;
}
Option* Option::check(PathCheck check) {
  if (check == PathCheck::ExistingFile) {
    option_->check(CLI::ExistingFile);
  } else {
    option_->check(CLI::ExistingDirectory);
  }
  return this;
}
Option* Option::check(const IsMember& allowed) {
  option_->check(CLI::IsMember(allowed.names));
  return this;
}
Option* Option::required() {
  option_->required();
  return this;
}
Option* Option::capture_default_str() {
  option_->capture_default_str();
  return this;
}
Option* Option::delimiter(char separator) {
  option_->delimiter(separator);
  return this;
}
Option* Option::excludes(Option* other) {
  option_->excludes(other->option_);
  return this;
}
Option* Option::excludes(const std::string& other_flag) {
  option_->excludes(other_flag);
  return this;
}
Option* Option::take_all() {
  option_->take_all();
  return this;
}
std::size_t Option::count() const { return option_->count(); }

App* App::add_subcommand(const std::string& name, const std::string& description) {
  return &store_->apps.emplace_back(app_->add_subcommand(name, description), store_);
}
Option* App::add_option(const std::string& name, std::string& value, const std::string& help) {
  return store_->keep(app_->add_option(name, value, help));
}
Option* App::add_option(const std::string& name, std::vector<std::string>& values, const std::string& help) {
  return store_->keep(app_->add_option(name, values, help));
}
Option* App::add_option(const std::string& name, std::uint16_t& value, const std::string& help) {
  return store_->keep(app_->add_option(name, value, help));
}
Option* App::add_flag(const std::string& flags, bool& value, const std::string& help) {
  return store_->keep(app_->add_flag(flags, value, help));
}
App* App::require_subcommand(int count) {
  app_->require_subcommand(count);
  return this;
}
bool App::parsed() const { return app_->parsed(); }
std::string App::get_name() const { return app_->get_name(); }

namespace {
// Checks the text and rewrites it as the plain decimal of the value it was read as, so that
// CLI11's own conversion, which reads a leading 0 as octal, sees what number_problem saw.
template <class T>
CLI::Validator number_validator(NumberRange<T> range) {
  return CLI::Validator(
      [range](std::string& text) {
        T value{};
        std::string problem = number_problem(text, range, value);
        if (problem.empty()) {
          if constexpr (sizeof(T) == 1) {
            text = fmt::format("{}", static_cast<int>(value));
          } else {
            text = fmt::format("{}", value);
          }
        }
        return problem;
      },
      fmt::format("in [{}, {}]", range.min, range.max));
}
}  // namespace

template <class T>
Option* add_number_option(App& command, const std::string& flags, T& value, const std::string& help, NumberRange<T> range) {
  return command.store()->keep(command.get()->add_option(flags, value, help)->transform(number_validator(range)));
}
template <class T>
Option* add_number_option(App& command, const std::string& flags, std::vector<T>& values, const std::string& help, NumberRange<T> range) {
  return command.store()->keep(command.get()->add_option(flags, values, help)->transform(number_validator(range)));
}

// The number types the commands use; a new one is one line here.
#define VIMU_NUMBER_OPTION(T)                                                                              \
  template Option* add_number_option<T>(App&, const std::string&, T&, const std::string&, NumberRange<T>); \
  template Option* add_number_option<T>(App&, const std::string&, std::vector<T>&, const std::string&, NumberRange<T>);
VIMU_NUMBER_OPTION(double)
VIMU_NUMBER_OPTION(int)
VIMU_NUMBER_OPTION(unsigned)
VIMU_NUMBER_OPTION(std::uint8_t)
VIMU_NUMBER_OPTION(std::uint16_t)
VIMU_NUMBER_OPTION(std::uint64_t)
VIMU_NUMBER_OPTION(std::int64_t)
#undef VIMU_NUMBER_OPTION

Program::Program(const std::string& description, const std::string& name, const std::string& version)
    : cli_(std::make_unique<CLI::App>(description, name)), store_(std::make_unique<Store>()) {
  cli_->set_version_flag("--version", version);
  cli_->require_subcommand(1);
  root_ = &store_->apps.emplace_back(cli_.get(), store_.get());
}

Program::~Program() = default;

bool Program::parse(int argc, char** argv, int& exit_status) {
  try {
    cli_->parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    exit_status = cli_->exit(error) == 0 ? 0 : 2;
    return false;
  }
  return true;
}

}  // namespace vimu::tools::cli
