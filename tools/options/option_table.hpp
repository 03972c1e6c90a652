#pragma once
// One table of a subcommand's settings, read from the command line and from a YAML file
// with the same checks. A YAML key is the long option's name with '_' for '-'; options
// given on the command line override the file. A new setting is one entry here.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "options/cli.hpp"
#include <yaml-cpp/yaml.h>

#include "cli.hpp"

namespace vimu::tools {

template <class Settings>
class OptionTable {
 public:
  // A text check returns the problem with a value, or an empty string.
  using TextCheck = std::function<std::string(const std::string&)>;

  template <class T>
  OptionTable& number(const std::string& name, T Settings::*member, NumberRange<T> range, const std::string& help) {
    entries_.push_back({name, [=](cli::App& app, Settings& s) { return add_number_option(app, "--" + name, s.*member, help, range); },
                        [=](const YAML::Node& node, Settings& s) {
                          T value{};
                          const std::string problem = number_problem(scalar(node), range, value);
                          if (!problem.empty()) throw std::invalid_argument(problem);
                          s.*member = value;
                        },
                        [=](const Settings& from, Settings& to) { to.*member = from.*member; }});
    return *this;
  }
  OptionTable& text(const std::string& name, std::string Settings::*member, const std::string& help, TextCheck check = {}) {
    entries_.push_back({name,
                        [=](cli::App& app, Settings& s) {
                          cli::Option* option = app.add_option("--" + name, s.*member, help);
                          if (check) option->check(check);
                          return option;
                        },
                        [=](const YAML::Node& node, Settings& s) {
                          const std::string value = scalar(node);
                          const std::string problem = check ? check(value) : std::string();
                          if (!problem.empty()) throw std::invalid_argument(problem);
                          s.*member = value;
                        },
                        [=](const Settings& from, Settings& to) { to.*member = from.*member; }});
    return *this;
  }
  // `flags` as CLI11 spells them ("--mlock", "--realtime,!--fast"); YAML: `name: true|false`.
  OptionTable& flag(const std::string& name, const std::string& flags, bool Settings::*member, const std::string& help) {
    entries_.push_back({name, [=](cli::App& app, Settings& s) { return app.add_flag(flags, s.*member, help); },
                        [=](const YAML::Node& node, Settings& s) { s.*member = boolean(node); },
                        [=](const Settings& from, Settings& to) { to.*member = from.*member; }});
    return *this;
  }
  // A repeatable option; in YAML a list or one scalar.
  OptionTable& list(const std::string& name, std::vector<std::string> Settings::*member, const std::string& help) {
    entries_.push_back({name, [=](cli::App& app, Settings& s) { return app.add_option("--" + name, s.*member, help)->take_all(); },
                        [=](const YAML::Node& node, Settings& s) {
                          (s.*member).clear();
                          if (node.IsScalar()) {
                            (s.*member).push_back(node.Scalar());
                          } else if (node.IsSequence()) {
                            for (const auto& item : node) (s.*member).push_back(scalar(item));
                          } else {
                            throw std::invalid_argument("expected a value or a list");
                          }
                        },
                        [=](const Settings& from, Settings& to) { to.*member = from.*member; }});
    return *this;
  }
  // A YAML-only alias (e.g. `fast: true` for `realtime: false`).
  OptionTable& yaml_alias(const std::string& key, std::function<void(const YAML::Node&, Settings&)> read) {
    aliases_.push_back({key, std::move(read)});
    return *this;
  }

  // Registers every entry on `app`, bound to `given`; option(name) finds one afterwards.
  void add_to(cli::App& app, Settings& given) {
    for (auto& entry : entries_) entry.option = entry.add(app, given);
  }
  cli::Option* option(const std::string& name) const {
    for (const auto& entry : entries_) {
      if (entry.name == name) return entry.option;
    }
    throw std::logic_error("no option " + name);
  }
  // Reads `path` over `settings`; returns the keys read. Throws std::runtime_error
  // "PATH:LINE: KEY: problem".
  std::vector<std::string> load_yaml(const std::string& path, Settings& settings) const {
    YAML::Node root;
    try {
      root = YAML::LoadFile(path);
    } catch (const YAML::Exception& error) {
      throw std::runtime_error(path + ": not valid YAML: " + error.what());
    }
    if (!root.IsMap()) throw std::runtime_error(path + ": expected a map of settings");
    std::vector<std::string> keys;
    for (const auto& item : root) {
      const std::string key = item.first.as<std::string>();
      const auto at = [&](const std::string& problem) {
        return std::runtime_error(path + ":" + std::to_string(item.second.Mark().line + 1) + ": " + key + ": " + problem);
      };
      try {
        if (!read_key(key, item.second, settings)) throw at("unknown key");
      } catch (const std::invalid_argument& error) {
        throw at(error.what());
      } catch (const YAML::Exception& error) {
        throw at(std::string("bad value: ") + error.what());
      }
      keys.push_back(key);
    }
    return keys;
  }
  // Copies into `settings` every option that was given on the command line.
  void apply_given(const Settings& given, Settings& settings) const {
    for (const auto& entry : entries_) {
      if (entry.option != nullptr && entry.option->count() > 0) entry.copy(given, settings);
    }
  }

  // A YAML scalar as text, a YAML boolean; std::invalid_argument otherwise.
  static std::string scalar(const YAML::Node& node) {
    if (!node.IsScalar()) throw std::invalid_argument("expected a single value");
    return node.Scalar();
  }
  static bool boolean(const YAML::Node& node) {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) throw std::invalid_argument("expected true or false");
    return value;
  }

 private:
  struct Entry {
    std::string name;
    std::function<cli::Option*(cli::App&, Settings&)> add;
    std::function<void(const YAML::Node&, Settings&)> read;
    std::function<void(const Settings&, Settings&)> copy;
    cli::Option* option = nullptr;
  };
  struct Alias {
    std::string key;
    std::function<void(const YAML::Node&, Settings&)> read;
  };
  static std::string yaml_key(std::string name) {
    for (char& c : name) {
      if (c == '-') c = '_';
    }
    return name;
  }
  bool read_key(const std::string& key, const YAML::Node& value, Settings& settings) const {
    for (const auto& entry : entries_) {
      if (yaml_key(entry.name) == key) {
        entry.read(value, settings);
        return true;
      }
    }
    for (const auto& alias : aliases_) {
      if (alias.key == key) {
        alias.read(value, settings);
        return true;
      }
    }
    return false;
  }
  std::vector<Entry> entries_;
  std::vector<Alias> aliases_;
};

}  // namespace vimu::tools
