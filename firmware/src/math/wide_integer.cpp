// The run-time copies of the portable 128-bit operations (see wide_integer.hpp). Only a build
// without a native __int128 calls them; the x86 build compiles them for its cross-check.
#include "vimu/firmware/math/wide_integer.hpp"

namespace vimu::firmware::wide::detail {

Pair multiply_runtime(Pair a, Pair b) { return multiply_inline(a, b); }  // (the 64-bit case is inline)
Division divide_unsigned_runtime(Pair n, Pair d) { return divide_unsigned_inline(n, d); }

}  // namespace vimu::firmware::wide::detail
