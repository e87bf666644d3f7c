// SPDX-License-Identifier: BSD-3-Clause
// Bad sweep files and sweep options (issue 14): one line, exit 2, nothing written — the sweep file is
// read and every point checked against the base experiment's key table before anything runs.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

// A valid two-point sweep of a short rod_chirp; each case replaces a part of it.
const std::string kHead = "kind = \"sweep\"\nbase = \"rod_chirp\"\n[set.sim]\nduration_s = 10.0\n";
const std::string kAxis = "[[axis]]\nkey = \"controller.phd.beta\"\nvalues = [0.2, 0.3]\n";

std::function<void(const fs::path&)> sweep_file(const std::string& text, const std::string& name = "s.toml") {
  return [=](const fs::path& d) { write_file(d / name, text); };
}

TEST(BadInputSweep, RefusedAndUntouched) {
  const std::vector<BadInput> cases = {
      {"unknown_axis_key", "sweep run s.toml --out o", 2, {"s.toml", "axis[0].key", "'robot.tip_mass'", "phdlab keys"},
       sweep_file(kHead + "[[axis]]\nkey = \"robot.tip_mass\"\nvalues = [1.0]\n")},
      {"value_out_of_range", "sweep run s.toml --out o", 2, {"s.toml", "axis[0].values[1]", "[0, 1)", "got 1.5"},
       sweep_file(kHead + "[[axis]]\nkey = \"controller.phd.beta\"\nvalues = [0.2, 1.5]\n")},
      {"array_element_out_of_range", "sweep run s.toml --out o", 2, {"s.toml", "axis[0].to", "robot.tip_masses_kg", "got 500.0"},
       sweep_file(kHead + "[[axis]]\nkey = \"robot.tip_masses_kg\"\nfrom = 0.5\nto = 500.0\nnum = 3\n")},
      {"cross_key_bound", "sweep run s.toml --out o", 2, {"s.toml", "point 1", "excitation.start_s", "rod_chirp.toml"},
       sweep_file(kHead + "[[axis]]\nkey = \"excitation.start_s\"\nvalues = [1.0, 50.0]\n")},
      {"empty_axis", "sweep plan s.toml", 2, {"s.toml", "axis[0].values", "at least one value"},
       sweep_file(kHead + "[[axis]]\nkey = \"controller.phd.beta\"\nvalues = []\n")},
      {"num_below_one", "sweep run s.toml --out o", 2, {"s.toml", "axis[0].num", "an integer in [1,", "got 0"},
       sweep_file(kHead + "[[axis]]\nkey = \"controller.phd.beta\"\nfrom = 0.1\nto = 0.5\nnum = 0\n")},
      {"random_without_n", "sweep run s.toml --out o", 2, {"s.toml", "key 'n'", "required key is missing"},
       sweep_file("mode = \"random\"\n" + kHead + kAxis)},
      {"n_without_random", "sweep run s.toml --out o", 2, {"s.toml", "key 'n'", "only used with mode = \"random\""},
       sweep_file("n = 4\n" + kHead + kAxis)},
      {"log_range_not_positive", "sweep run s.toml --out o", 2, {"s.toml", "axis[0].from", "> 0 with scale = \"log\""},
       sweep_file(kHead + "[[axis]]\nkey = \"controller.phd.beta\"\nfrom = 0.0\nto = 0.5\nnum = 3\nscale = \"log\"\n")},
      {"zip_unequal", "sweep run s.toml --out o", 2, {"s.toml", "axis[1]", "equal length"},
       sweep_file("mode = \"zip\"\n" + kHead + kAxis + "[[axis]]\nkey = \"controller.phd.k\"\nvalues = [10.0]\n")},
      {"duplicate_axis", "sweep run s.toml --out o", 2, {"s.toml", "axis[1].key", "already axis[0]"},
       sweep_file(kHead + kAxis + kAxis)},
      {"no_axis", "sweep run s.toml --out o", 2, {"s.toml", "key 'axis'", "at least one [[axis]]"}, sweep_file(kHead)},
      {"unknown_sweep_key", "sweep run s.toml --out o", 2, {"s.toml", "unknown key 'repeat'"},
       sweep_file("repeat = 2\n" + kHead + kAxis)},
      {"unknown_set_key", "sweep run s.toml --out o", 2, {"s.toml", "set.sim.dt", "not a key of rod experiments"},
       sweep_file(kHead + "dt = 0.001\n" + kAxis)},
      {"set_value_out_of_range", "sweep run s.toml --out o", 2, {"s.toml", "set.sim.dt_s", "got 1.0"},
       sweep_file(kHead + "dt_s = 1.0\n" + kAxis)},
      {"sweep_of_a_sweep", "sweep run s.toml --out o", 2, {"s.toml", "key 'base'", "is a sweep file"},
       [](const fs::path& d) {
         write_file(d / "inner.toml", kHead + kAxis);
         std::string outer = kHead + kAxis;
         outer.replace(outer.find("rod_chirp"), 9, "inner.toml");
         write_file(d / "s.toml", outer);
       }},
      {"unknown_base", "sweep run s.toml --out o", 2, {"s.toml", "key 'base'", "unknown experiment 'rod_chrip'"},
       sweep_file("kind = \"sweep\"\nbase = \"rod_chrip\"\n" + kAxis)},
      {"an_experiment_not_a_sweep", "sweep run rod_chirp --out o", 2, {"rod_chirp.toml", "key 'kind'", "use phdlab run"}},
      {"unknown_sweep", "sweep run rod_inertia_swep --out o", 2, {"unknown sweep 'rod_inertia_swep'", "rod_inertia_sweep"}},
      {"malformed_toml", "sweep plan s.toml", 2, {"s.toml:2", "malformed TOML"}, sweep_file("kind = \"sweep\"\n[axis\n")},
      {"bad_shard", "sweep run s.toml --shard 2/2 --out o", 2, {"--shard '2/2'", "0 <= I < N"}, sweep_file(kHead + kAxis)},
      {"bad_index", "sweep run s.toml --index 5 --out o", 2, {"--index '5'", "[0, 1]"}, sweep_file(kHead + kAxis)},
      {"out_of_another_sweep", "sweep run s.toml --out o", 2, {"--out o", "manifest of another sweep"},
       [](const fs::path& d) {
         write_file(d / "s.toml", kHead + kAxis);
         write_file(d / "o" / "manifest.csv", "index,run_id,controller.phd.beta\n0,0123456789abcdef,0.7\n");
       }},
      {"out_a_users_folder", "sweep run s.toml --out o", 2, {"--out o", "not a sweep folder"},
       [](const fs::path& d) {
         write_file(d / "s.toml", kHead + kAxis);
         write_file(d / "o" / "thesis.tex", "keep");
       }},
      {"collect_not_a_sweep", "sweep collect o", 2, {"o: not a sweep folder"},
       [](const fs::path& d) { write_file(d / "o" / "thesis.tex", "keep"); }},
      {"submit_bad_out", "sweep submit s.toml --out o --dry-run", 2, {"--out o", "not a sweep folder"},
       [](const fs::path& d) {
         write_file(d / "s.toml", kHead + kAxis);
         write_file(d / "o" / "thesis.tex", "keep");
       }},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

// A second `sweep run` on a folder in use refuses at once, naming the holder (here: this test holds the lock).
TEST(BadInputSweep, FolderInUseIsRefused) {
  int fd = -1;
  const BadInput c{"in_use", "sweep run s.toml --out o", 2, {"o: another phdlab sweep run", "pid 4242 on testhost"},
                   [&](const fs::path& d) {
                     write_file(d / "s.toml", kHead + kAxis);
                     fs::create_directories(d / "o");
                     const CliResult plan = phdlab_in(d, "sweep plan s.toml > o/manifest.csv");
                     ASSERT_EQ(plan.status, 0) << plan.output;
                     write_file(d / "o" / ".sweep.lock", "pid 4242 on testhost\n");
                     fd = ::open((d / "o" / ".sweep.lock").c_str(), O_RDWR);
                     ASSERT_GE(fd, 0);
                     ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
                   }};
  expect_refused(c);
  ::close(fd);
}

}  // namespace
}  // namespace phd::test
