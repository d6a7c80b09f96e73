// `sample --view`: the sampled postures on a viewer page (the page itself is tested in test_view.cpp).
#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace vtmotion {
namespace {

class SampleView : public test::CliTest {};

TEST_F(SampleView, WritesAPageOfThePostures) {
  const char* three = std::getenv("VTMOTION_THREE_DIR");
  if (!three || !*three) GTEST_SKIP() << "needs three.js (VTMOTION_THREE_DIR; tools/install_clients.sh)";
  const std::string skel = test::sh_quote(std::string(VTMOTION_SOURCE_DIR) + "/examples/02_01.bvh");
  const std::string out = test::sh_quote((dir_ / "s.bvh").string()), page = test::sh_quote((dir_ / "s.html").string());
  const auto r = run("sample --skeleton " + skel + " --count 4 --seed 3 -o " + out + " --view " + page);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_text_file(dir_ / "s.html");
  EXPECT_NE(html.find("sample --method vt"), std::string::npos);
  EXPECT_NE(html.find("<html"), std::string::npos);
  // Without three.js the run stops before the work and writes nothing.
  const auto bad = shell("VTMOTION_THREE_DIR=" + test::sh_quote((dir_ / "none").string()) + " " + test::sh_quote(cli()) +
                         " sample --skeleton " + skel + " --count 4 -o " + test::sh_quote((dir_ / "t.bvh").string()) +
                         " --view " + test::sh_quote((dir_ / "t.html").string()));
  EXPECT_EQ(bad.status, 1);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "t.bvh"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "t.html"));
}

}  // namespace
}  // namespace vtmotion
