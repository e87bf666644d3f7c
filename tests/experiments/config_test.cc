// Experiment-file reading: types, ranges, overrides, unknown keys, and the resolved file.
#include "experiments/config.h"

#include <gtest/gtest.h>

#include "physics/errors.h"

namespace phd::exp {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, TypedReadsWithDefaultsAndOverrides) {
  Config c = Config::load_string("a = 1.5\n[t]\nn = 3\nname = \"x\"\n", "test.toml",
                                 {"t.n=7", "t.word=match", "new.flag=true"});
  EXPECT_DOUBLE_EQ(c.get_double("a"), 1.5);
  EXPECT_EQ(c.get_int("t.n"), 7);
  EXPECT_EQ(c.get_string("t.name"), "x");
  EXPECT_EQ(c.get_string("t.word"), "match");  // bare words are strings
  EXPECT_TRUE(c.get_bool("new.flag"));
  EXPECT_DOUBLE_EQ(c.get_double("missing", 2.0), 2.0);
  EXPECT_DOUBLE_EQ(c.get_double("t.n"), 7.0);  // integers read as numbers
  EXPECT_NO_THROW(c.check_unknown_keys());
  const std::string resolved = c.resolved_toml();
  EXPECT_NE(resolved.find("missing = 2"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("n = 7"), std::string::npos) << resolved;
}

TEST(Config, ErrorsNameTheFileAndTheKey) {
  Config c = Config::load_string("[controller.phd]\nbeta = 1.5\nk = \"stiff\"\nbetaa = 0.3\n", "exp.toml");
  std::string e = error_of([&] { c.get_double_in("controller.phd.beta", 0.3, 0.0, 0.99); });
  EXPECT_NE(e.find("exp.toml: key 'controller.phd.beta'"), std::string::npos) << e;
  EXPECT_NE(e.find("got 1.5"), std::string::npos) << e;
  e = error_of([&] { c.get_double("controller.phd.k"); });
  EXPECT_NE(e.find("'controller.phd.k': expected a number"), std::string::npos) << e;
  e = error_of([&] { c.get_double("controller.phd.required"); });
  EXPECT_NE(e.find("required key is missing"), std::string::npos) << e;
  e = error_of([&] { c.check_unknown_keys(); });
  EXPECT_NE(e.find("unknown key 'controller.phd.betaa'"), std::string::npos) << e;
  e = error_of([&] { c.get_choice("controller.phd.type", {"pd", "phd"}, std::string("hyper")); });
  EXPECT_NE(e.find("one of \"pd\", \"phd\""), std::string::npos) << e;
}

TEST(Config, MalformedInputs) {
  std::string e = error_of([] { Config::load_string("a = [1, 2\n", "bad.toml"); });
  EXPECT_NE(e.find("bad.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed TOML"), std::string::npos) << e;
  e = error_of([] { Config::load_file("/no/such/file.toml"); });
  EXPECT_NE(e.find("/no/such/file.toml: cannot open"), std::string::npos) << e;
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"novalue"}); });
  EXPECT_NE(e.find("--set 'novalue': expected key=value"), std::string::npos) << e;
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"a.b=2"}); });
  EXPECT_NE(e.find("not a table"), std::string::npos) << e;
}

// Found by tests/fuzz/experiment_reader_fuzz: an integer beyond 2^53 has no exact double, and the
// reader took toml++'s empty answer for a value (0 in a Release build, an assertion with checks on).
TEST(Config, IntegersBeyondTwoToThe53AreReadAsTheNearestNumber) {
  Config c = Config::load_string("big = 9007199254740993\nlist = [1, -9223372036854775807]\n", "big.toml");
  EXPECT_EQ(c.get_double("big"), 9007199254740992.0);
  const std::vector<double> list = c.get_doubles("list");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1], -9223372036854775807.0);
  const std::string e = error_of([&] { c.get_double_in("big", std::nullopt, 0.0, 1.0); });
  EXPECT_NE(e.find("big.toml: key 'big': expected a number in [0, 1], got 9007199254740993"), std::string::npos) << e;
}

}  // namespace
}  // namespace phd::exp
