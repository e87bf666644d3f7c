// SPDX-License-Identifier: BSD-3-Clause
// Experiment-file reading: types, ranges, overrides, unknown keys, and the resolved file.
#include "tests/experiments/input_error_of.h"
#include "experiments/config.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>

#include "physics/errors.h"

namespace phd::exp {
namespace {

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

// A bad key or value given with --set says so (the file is not to blame) and an unknown key names
// the nearest key the experiment reads.
TEST(Config, ErrorsOfAnOverrideNameTheSetAndTheNearestKey) {
  Config c = Config::load_string("[controller.phd]\nbeta = 0.2\n", "exp.toml", {"controller.phd.beta=abc"});
  std::string e = error_of([&] { c.get_double("controller.phd.beta"); });
  EXPECT_NE(e.find("exp.toml: key 'controller.phd.beta': expected a number, got \"abc\" (set as "
                   "controller.phd.beta = \"abc\", not from the file)"),
            std::string::npos)
      << e;
  Config typo = Config::load_string("[controller.phd]\nbeta = 0.2\n", "exp.toml", {"controller.phd.bta=0.3"});
  typo.get_double("controller.phd.beta");
  e = error_of([&] { typo.check_unknown_keys(); });
  EXPECT_NE(e.find("unknown key 'controller.phd.bta' (set as controller.phd.bta = 0.3, not from the file; misspelt, or not used by "
                   "this experiment; did you mean 'controller.phd.beta'?)"),
            std::string::npos)
      << e;
  Config plain = Config::load_string("[sim]\ndt_s = 0.001\nzzz = 1\n", "exp.toml");
  plain.get_double("sim.dt_s");
  e = error_of([&] { plain.check_unknown_keys(); });
  EXPECT_EQ(e.find("set as"), std::string::npos) << e;
  EXPECT_EQ(e.find("did you mean"), std::string::npos) << "nothing near 'sim.zzz': " << e;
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


TEST(Config, ArrayErrorsNameTheIndexAndNumbersPrintShortest) {
  Config c = Config::load_string("m = [0.66, -4.56]\nw = [1.0, \"x\"]\ns = [\"a\", 2]\nd = [1.5, 2.5, 1.5]\nx = 0.3\n",
                                 "arr.toml");
  std::string e = error_of([&] { c.get_doubles_in("m", std::nullopt, 0.001, 100.0); });
  EXPECT_NE(e.find("arr.toml: key 'm[1]': expected a number in [0.001, 100], got -4.56"), std::string::npos) << e;
  e = error_of([&] { c.get_doubles("w"); });
  EXPECT_NE(e.find("key 'w[1]': expected a finite number, got \"x\""), std::string::npos) << e;
  e = error_of([&] { c.get_strings("s"); });
  EXPECT_NE(e.find("key 's[1]': expected a string, got 2"), std::string::npos) << e;
  e = error_of([&] { c.get_doubles_in("d", std::nullopt, 0.0, 10.0, 1, true); });
  EXPECT_NE(e.find("key 'd[2]': expected distinct values (1.5 is also at [0])"), std::string::npos) << e;
  e = error_of([&] { c.get_double_in("x", std::nullopt, 1e-6, 0.01); });
  EXPECT_NE(e.find("expected a number in [1e-06, 0.01], got 0.3"), std::string::npos) << e;
  EXPECT_EQ(e.find("0.2999"), std::string::npos) << e;
  EXPECT_EQ(Config::format_number(0.1 + 0.2), "0.30000000000000004");  // exact, not rounded away
}

TEST(Config, IntegersAreRangeCheckedBeforeNarrowing) {
  Config c = Config::load_string("d = 2147483649\nw = 4294968576\n", "int.toml");
  std::string e = error_of([&] { c.get_int_in("d", 1, 1, 1000000); });
  EXPECT_NE(e.find("key 'd': expected an integer in [1, 1000000], got 2147483649"), std::string::npos) << e;
  e = error_of([&] { c.get_int_in("w", 1280, 2, 7680); });
  EXPECT_NE(e.find("key 'w'"), std::string::npos) << e;
  EXPECT_EQ(c.get_int_in("missing", 7, 1, 10), 7);
}

TEST(Config, NamesAreSafeFolderNames) {
  Config c = Config::load_string("a = \"../../etc/evil\"\nb = \".x\"\nc = \"ok_name-1.2\"\nd = \"a b\"\ne = \"\"\n", "n.toml");
  for (const char* k : {"a", "b", "d", "e"}) {
    const std::string e = error_of([&] { c.get_name(k); });
    EXPECT_NE(e.find("n.toml: key '" + std::string(k) + "': expected a name of 1 to 64"), std::string::npos) << e;
  }
  EXPECT_EQ(c.get_name("c"), "ok_name-1.2");
  EXPECT_NE(error_of([&] { c.check_name("k", std::string(65, 'a')); }), "");
  EXPECT_EQ(error_of([&] { c.check_name("k", std::string(64, 'a')); }), "");
}

TEST(Config, ExactLabelsAreDistinctForDistinctValues) {
  EXPECT_EQ(exact_label(0.66), "0.66");  // the shipped case names are unchanged
  EXPECT_EQ(exact_label(4.56), "4.56");
  EXPECT_EQ(exact_label(0.0), "0.00");
  EXPECT_EQ(exact_label(5.0), "5.00");
  EXPECT_EQ(exact_label(1.001), "1.001");
  EXPECT_EQ(exact_label(1.004), "1.004");
  EXPECT_EQ(exact_label(1e-3), "0.001");
  // Neighbouring doubles still differ, and every label is digits and one '.'.
  const double a = 0.66, b = std::nextafter(0.66, 1.0);
  EXPECT_NE(exact_label(a), exact_label(b));
  EXPECT_EQ(std::stod(exact_label(b)), b);
  EXPECT_EQ(exact_label(100.0 / 3.0).find_first_not_of("0123456789."), std::string::npos);
}

TEST(Config, SetValuesAreOneTomlValue) {
  std::string e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"a=1\nb=2"}); });
  EXPECT_NE(e.find("--set 'a=1\\nb=2': the value holds a newline"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"a=[1,"}); });
  EXPECT_NE(e.find("--set 'a=[1,': '[1,' is not one TOML value"), std::string::npos) << e;
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"a=1 2"}); });
  EXPECT_NE(e.find("not one TOML value"), std::string::npos) << e;
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"a="}); });
  EXPECT_NE(e.find("not one TOML value"), std::string::npos) << e;
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"a..b=1"}); });
  EXPECT_NE(e.find("dotted key"), std::string::npos) << e;
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {"\"a\"=1"}); });
  EXPECT_NE(e.find("dotted key"), std::string::npos) << e;
  // Bare words stay strings: words, paths; and TOML values stay what they are.
  Config c = Config::load_string("", "x.toml", {"w=match", "p=../rigs/my_rod.urdf", "f=2.0", "i=3", "q=\"a b\"",
                                                "arr=[1, 2.5]", "b=false", "t=1e-3x"});
  EXPECT_EQ(c.get_string("w"), "match");
  EXPECT_EQ(c.get_string("p"), "../rigs/my_rod.urdf");
  EXPECT_DOUBLE_EQ(c.get_double("f"), 2.0);
  EXPECT_EQ(c.get_int("i"), 3);
  EXPECT_EQ(c.get_string("q"), "a b");
  EXPECT_EQ(c.get_doubles("arr"), (std::vector<double>{1.0, 2.5}));
  EXPECT_FALSE(c.get_bool("b"));
  EXPECT_EQ(c.get_string("t"), "1e-3x");  // a word; get_double would then refuse it, naming the key
  // Spaces around '=' as TOML writes them are fine.
  Config spaced = Config::load_string("", "x.toml", {"sim.dt_s = 0.002", " w =  match "});
  EXPECT_DOUBLE_EQ(spaced.get_double("sim.dt_s"), 0.002);
  EXPECT_EQ(spaced.get_string("w"), "match");
  e = error_of([] { Config::load_string("a = 1\n", "x.toml", {" =1"}); });
  EXPECT_NE(e.find("expected key=value"), std::string::npos) << e;
}

TEST(Config, ResolvedTomlIsShortestAndReadsBackEqual) {
  const std::string text =
      "name = \"quo\\\"te\\\\ and\\ttab\"\nx = 0.3\ntwo = 2.0\nn = 7\nbig = 1e300\nsmall = 1e-06\nneg = -0.5\n"
      "arr = [0.66, 4.56, 1.0]\nwords = [\"a\", \"b\"]\nflag = true\n[t]\ny = 0.1\n[t.deep]\nz = 3\n[u.v]\nw = \"é\"\n"
      "[\"odd key\"]\nk = 1\n";
  Config c = Config::load_string(text, "r.toml");
  c.get_string("name");
  for (const char* k : {"x", "two", "big", "small", "neg", "t.y"}) c.get_double(k);
  c.get_int("n");
  c.get_int("t.deep.z");
  c.get_doubles("arr");
  c.get_strings("words");
  c.get_bool("flag");
  c.get_string("u.v.w");
  c.get_int("odd key.k");
  c.get_double("default_float", 4.0);
  const std::string resolved = c.resolved_toml();
  for (const char* want : {"x = 0.3\n", "two = 2.0\n", "n = 7\n", "arr = [0.66, 4.56, 1.0]\n", "y = 0.1\n",
                           "default_float = 4.0\n", "small = 1e-06\n", "[t.deep]\n", "[\"odd key\"]\n"}) {
    EXPECT_NE(resolved.find(want), std::string::npos) << want << " not in:\n" << resolved;
  }
  EXPECT_EQ(resolved.find("0.2999"), std::string::npos) << resolved;
  const toml::table back = toml::parse(resolved);
  const toml::table original = toml::parse("default_float = 4.0\n" + text);
  EXPECT_TRUE(back["two"].is_floating_point());
  EXPECT_TRUE(back["n"].is_integer());
  EXPECT_TRUE(back["arr"][2].is_floating_point());
  EXPECT_EQ(back["name"].value_or(std::string()), "quo\"te\\ and\ttab");
  // Everything read comes back equal, key for key (default_float sits at the top level).
  toml::table expected = original;
  EXPECT_EQ(back, expected) << resolved;
}

TEST(Config, ExperimentFilesMustBeSmallRegularFiles) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("phdlab_cfg-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string fifo = (dir / "e.toml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string e = error_of([&] { Config::load_file(fifo); });  // returns at once: never opened
  EXPECT_NE(e.find(fifo + ": experiment file is not a regular file (it is a FIFO)"), std::string::npos) << e;
  e = error_of([&] { Config::load_file("/dev/zero"); });
  EXPECT_NE(e.find("/dev/zero: experiment file is not a regular file (it is a character device)"), std::string::npos) << e;
  const std::string big = (dir / "big.toml").string();
  std::ofstream(big).put('#');
  std::filesystem::resize_file(big, 1024 * 1024 + 1);
  e = error_of([&] { Config::load_file(big); });
  EXPECT_NE(e.find("more than the 1 MiB accepted"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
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
