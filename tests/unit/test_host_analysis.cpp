// vimu::host_analysis alone (this program links only it): --terms letters choose the textbook
// fit's terms by IEEE Std 952's letters (Q N B K R), "all" keeps every one, and an unknown
// letter is refused naming it and the letters there are.
#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <string>

#include "vimu/host/analysis/noise_report.hpp"

namespace {

using vimu::host::analysis::fit_options_from_terms;

std::array<bool, 5> enabled(const std::string& terms) {
  const auto options = fit_options_from_terms(terms);
  return {options.enabled[0], options.enabled[1], options.enabled[2], options.enabled[3], options.enabled[4]};
}

TEST(HostAnalysis, TermLettersPickTheTextbookTerms) {
  // The textbook order: quantization, white noise, bias instability, random walk, rate ramp.
  EXPECT_EQ(enabled("all"), (std::array<bool, 5>{true, true, true, true, true}));
  EXPECT_EQ(enabled("NK"), (std::array<bool, 5>{false, true, false, true, false}));
  EXPECT_EQ(enabled("Q,B,R"), (std::array<bool, 5>{true, false, true, false, true}));
  EXPECT_EQ(enabled("KN"), enabled("NK"));
}

TEST(HostAnalysis, AnUnknownLetterIsRefusedByName) {
  try {
    fit_options_from_terms("NX");
    FAIL() << "accepted X";
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()), "unknown noise term 'X' (use Q, N, B, K, R or all)");
  }
  EXPECT_THROW(fit_options_from_terms("n"), std::invalid_argument);  // letters are upper case
}

}  // namespace
