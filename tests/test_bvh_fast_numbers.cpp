// The MOTION reader's fast decimal path must give exactly std::from_chars' double for every
// token (it is an optimisation, not an approximation), and hand over anything it does not
// handle (exponents, long mantissas, bad text) to the general path unchanged.
#include <gtest/gtest.h>

#include <charconv>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "vtmotion/bvh.hpp"

namespace {

double reference(const std::string& token) {
  const char* b = token.data();
  if (*b == '+') ++b;
  double v = 0;
  const auto r = std::from_chars(b, token.data() + token.size(), v, std::chars_format::general);
  EXPECT_EQ(r.ptr, token.data() + token.size()) << token;
  return v;
}

std::string bvh_with_rows(const std::vector<std::string>& tokens, int per_row, const char* sep = " ") {
  std::string s =
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: " +
      std::to_string(tokens.size() / per_row) + "\nFrame Time: 0.01\n";
  for (size_t i = 0; i < tokens.size(); ++i) {
    s += tokens[i];
    s += (i + 1) % per_row == 0 ? "\r\n" : sep;
  }
  return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(BvhFastNumbers, MatchesFromCharsBitForBit) {
  std::mt19937_64 rng(12345);
  std::vector<std::string> tokens = {"0",  "-0", "+0", ".5", "5.", "-.25", "+7", "00012.5000", "1e-14",
                                     "-1.6201e-014", "9007199254740993", "9007199254740992.5",
                                     "0.1", "0.3", "1234567890123456789", "12345678901234567890",
                                     "0.00000000000000000001", "-123456.789012345678"};
  std::uniform_int_distribution<int> digits(1, 21), sign(0, 2);
  for (int i = 0; i < 30000; ++i) {
    std::string t;
    const int s = sign(rng);
    if (s == 1) t += '-';
    if (s == 2 && i % 7 == 0) t += '+';
    const int n = digits(rng);
    const int dot = static_cast<int>(rng() % (n + 1));
    for (int d = 0; d < n; ++d) {
      if (d == dot) t += '.';
      t += static_cast<char>('0' + rng() % 10);
    }
    if (i % 11 == 0) t += "e" + std::to_string(static_cast<int>(rng() % 40) - 20);
    tokens.push_back(t);
  }
  // Shortest round-trip texts of random doubles, as our own writer produces them.
  std::uniform_real_distribution<double> u(-400, 400);
  for (int i = 0; i < 6000; ++i) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, u(rng));
    tokens.emplace_back(buf, r.ptr);
  }
  while (tokens.size() % 6) tokens.push_back("1");
  const auto m = vtmotion::parse_bvh(bvh_with_rows(tokens, 6), "numbers.bvh");
  ASSERT_EQ(m.motion.values.size(), tokens.size());
  int mismatches = 0;
  for (size_t i = 0; i < tokens.size(); ++i) {
    const double want = reference(tokens[i]);
    if (!same_bits(m.motion.values[i], want) && ++mismatches < 10)
      ADD_FAILURE() << "token '" << tokens[i] << "' read as " << m.motion.values[i] << ", from_chars gives " << want;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_TRUE(std::signbit(m.motion.values[1]));  // "-0" stays negative zero
}

TEST(BvhFastNumbers, TabsAndBlankRunsSeparateValues) {
  const auto m = vtmotion::parse_bvh(bvh_with_rows({"1", "2.5", "-3", "4", "5", "6"}, 6, " \t  "), "tabs.bvh");
  ASSERT_EQ(m.motion.frame_count, 1);
  EXPECT_EQ(m.motion.values, (std::vector<double>{1, 2.5, -3, 4, 5, 6}));
}

TEST(BvhFastNumbers, BadTokensStillFailWithTheirColumn) {
  for (const char* bad : {"1.2.3", "-", ".", "1x", "--1", "1e", "nan", "inf", "1e999", "+-5", "++5", "+", "-+5", "+-1e3"}) {
    const std::string text = bvh_with_rows({"1", "2", bad, "4", "5", "6"}, 6);
    try {
      vtmotion::parse_bvh(text, "bad.bvh");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const vtmotion::ParseError& e) {
      EXPECT_EQ(e.where().line, 14) << bad;
      EXPECT_EQ(e.where().column, 5) << bad;  // "1 2 " then the token
    }
  }
}

}  // namespace
