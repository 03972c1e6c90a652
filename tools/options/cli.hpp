#pragma once
// The command line as the subcommands see it: CLI11's App and Option behind a narrow,
// non-template interface, so that CLI11's headers (2.1 is header-only: 8-10 s of CPU per
// translation unit at -O3) are compiled once, in cli.cpp, not in every command. The names
// and the pointer style are CLI11's (`command->add_option(...)->check(...)->required()`);
// what a command needs that is not here is one declaration here and its line in cli.cpp.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "vimu/host/io/number_parse.hpp"

namespace vimu::tools {
using host::io::kMaxDuration_s;
using host::io::kMaxGravity_m_s2;
using host::io::kMaxSamples;
using host::io::number_problem;
using host::io::NumberRange;
using host::io::parse_number;
}  // namespace vimu::tools

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace vimu::tools::cli {

// A check returns the problem with a value, or an empty string; a transform may also rewrite
// the text before it is converted.
using TextCheck = std::function<std::string(const std::string&)>;
using TextTransform = std::function<std::string(std::string&)>;
enum class PathCheck : std::uint8_t { ExistingFile, ExistingDirectory };
inline constexpr PathCheck ExistingFile = PathCheck::ExistingFile;
inline constexpr PathCheck ExistingDirectory = PathCheck::ExistingDirectory;
struct IsMember {
  IsMember(std::initializer_list<std::string> allowed) : names(allowed) {}
  std::vector<std::string> names;
};

class Option {
 public:
  explicit Option(CLI::Option* option) : option_(option) {}
  Option* check(TextCheck check);
  Option* transform(TextTransform transform);
  Option* check(PathCheck check);
  Option* check(const IsMember& allowed);
  Option* required();
  Option* capture_default_str();  // --help shows the value it has now
  Option* delimiter(char separator);
  Option* excludes(Option* other);
  Option* excludes(const std::string& other_flag);
  Option* take_all();  // a repeated option keeps every value
  std::size_t count() const;

 private:
  CLI::Option* option_;
};

class App;
struct Store;  // every App and Option wrapper of one command line, at stable addresses

class App {
 public:
  App(CLI::App* app, Store* store) : app_(app), store_(store) {}
  App* add_subcommand(const std::string& name, const std::string& description);
  Option* add_option(const std::string& name, std::string& value, const std::string& help);
  Option* add_option(const std::string& name, std::vector<std::string>& values, const std::string& help);
  Option* add_option(const std::string& name, std::uint16_t& value, const std::string& help);
  Option* add_flag(const std::string& flags, bool& value, const std::string& help);
  App* require_subcommand(int count);
  bool parsed() const;
  std::string get_name() const;
  CLI::App* get() const { return app_; }
  Store* store() const { return store_; }

 private:
  CLI::App* app_;
  Store* store_;
};

// --NAME VALUE bound to `value`, refusing NaN, infinities, garbage and values out of `range`
// (number_parse.hpp's checks; CLI11's own ranges let NaN through). Lists: every element.
template <class T>
Option* add_number_option(App& command, const std::string& flags, T& value, const std::string& help, NumberRange<T> range);
template <class T>
Option* add_number_option(App& command, const std::string& flags, std::vector<T>& values, const std::string& help, NumberRange<T> range);

// The program's command line: owns CLI11's root App and every wrapper.
class Program {
 public:
  Program(const std::string& description, const std::string& name, const std::string& version);
  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  App& app() { return *root_; }
  // Parses; false with `exit_status` set when the program should stop (--help, --version: 0;
  // a bad command line: the message printed, 2).
  bool parse(int argc, char** argv, int& exit_status);

 private:
  std::unique_ptr<CLI::App> cli_;
  std::unique_ptr<Store> store_;
  App* root_ = nullptr;
};

}  // namespace vimu::tools::cli
