#pragma once
// Numbers as command-line options: number_parse.hpp's checks bound to the command line
// (cli.hpp; the definitions are in cli.cpp, with CLI11).
#include "cli.hpp"

namespace vimu::tools {

using cli::add_number_option;

}  // namespace vimu::tools
