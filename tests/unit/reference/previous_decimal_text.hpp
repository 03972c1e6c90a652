#pragma once
#include <string_view>

#include "vimu/host/text/decimal_text.hpp"

namespace vimu::tests::previous {

host::text::DecimalText parse_decimal(std::string_view text);

}  // namespace vimu::tests::previous
