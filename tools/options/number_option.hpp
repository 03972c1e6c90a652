#pragma once
// Numbers as command-line options: number_parse.hpp's checks bound to CLI11.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "number_parse.hpp"

namespace vimu::tools {

// A CLI validator for NumberRange<T>; names the option in CLI11's message.
template <class T>
CLI::Validator number_validator(NumberRange<T> range) {
  return CLI::Validator(
      [range](std::string& text) {
        T value{};
        return number_problem(text, range, value);
      },
      fmt::format("in [{}, {}]", range.min, range.max));
}

// --NAME VALUE bound to `value`, refusing NaN, infinities, garbage and values out of `range`.
template <class T>
CLI::Option* add_number_option(CLI::App& command, const std::string& flags, T& value, const std::string& help,
                               NumberRange<T> range) {
  return command.add_option(flags, value, help)->check(number_validator(range));
}

// A list option (--NAME a,b,c or repeated): every element checked as above.
template <class T>
CLI::Option* add_number_option(CLI::App& command, const std::string& flags, std::vector<T>& values, const std::string& help,
                               NumberRange<T> range) {
  return command.add_option(flags, values, help)->check(number_validator(range));
}

}  // namespace vimu::tools
