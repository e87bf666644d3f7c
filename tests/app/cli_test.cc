// SPDX-License-Identifier: BSD-3-Clause
// The phdlab executable as a user meets it: exit statuses, one-line messages, nothing left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

Result phdlab(const std::string& args) {
  const std::string cmd = std::string(PHDLAB_BIN) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

fs::path scratch(const std::string& name) {
  // Per process: several checkouts may run this suite at once on one machine.
  const fs::path d = fs::temp_directory_path() / ("phdlab_cli_tests_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string write(const fs::path& p, const std::string& content) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << content;
  return p.string();
}

std::string shipped(const std::string& rel) { return std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + rel; }

std::string read(const fs::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// A bad input: exit 2, one line on stderr containing every fragment, no output directory.
void expect_bad_input(const std::string& args, const std::vector<std::string>& fragments, const fs::path& out) {
  const Result r = phdlab(args + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  for (const auto& f : fragments) EXPECT_NE(r.output.find(f), std::string::npos) << "'" << f << "' not in: " << r.output;
  EXPECT_FALSE(fs::exists(out)) << "a failed run left " << out;
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(out.filename().string() + ".partial"), std::string::npos);
  }
}

TEST(Cli, HelpAndList) {
  EXPECT_EQ(phdlab("--help").status, 0);
  EXPECT_EQ(phdlab("run --help").status, 0);
  const Result r = phdlab("list");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("rod_chirp"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Fig. 5"), std::string::npos) << r.output;
  EXPECT_EQ(phdlab("frobnicate").status, 2);
  EXPECT_EQ(phdlab("").status, 2);
}

TEST(Cli, BadExperimentFiles) {
  const fs::path dir = scratch("bad_files");
  const fs::path out = dir / "out";
  const std::string base = read(shipped("experiments/rod_chirp.toml"));
  expect_bad_input("run " + (dir / "missing.toml").string(), {"missing.toml", "cannot open"}, out);
  expect_bad_input("run nosuchexperiment", {"unknown experiment 'nosuchexperiment'", "rod_chirp"}, out);
  expect_bad_input("run " + write(dir / "malformed.toml", "name = \"x\"\n[sim\n"), {"malformed.toml:2", "malformed TOML"}, out);
  expect_bad_input("run " + write(dir / "unknown.toml", base + "\n[extra]\nfoo = 1\n"), {"unknown.toml", "unknown key 'extra.foo'"},
                   out);
  std::string wrong_type = base;
  wrong_type.replace(wrong_type.find("duration_s = 60.0"), 17, "duration_s = \"long\"");
  expect_bad_input("run " + write(dir / "type.toml", wrong_type), {"type.toml", "'sim.duration_s'", "expected a number"}, out);
}

TEST(Cli, BadValuesThroughSet) {
  const fs::path out = scratch("bad_values") / "out";
  expect_bad_input("run rod_chirp --set robot.tip_masses_kg=[0.66,-4.56]", {"rod_chirp.toml", "'robot.tip_masses_kg[1]'", "got -4.56"}, out);
  expect_bad_input("run rod_chirp --set controller.phd.d=-1", {"'controller.phd.d'", "[0, 1000]", "got -1"}, out);
  expect_bad_input("run rod_chirp --set controller.phd.beta=1.5", {"'controller.phd.beta'", "[0, 1)"}, out);
  expect_bad_input("run rod_chirp --set controller.phd.epsilon=-2", {"either beta or epsilon"}, out);
  expect_bad_input("run rod_chirp --set nokeyvalue", {"--set 'nokeyvalue'", "key=value"}, out);
  expect_bad_input("run rod_chirp --seed minus", {"--seed"}, out);
}

TEST(Cli, BadUrdfAndMeshes) {
  const fs::path dir = scratch("bad_urdf");
  const fs::path out = dir / "out";
  expect_bad_input("run rod_chirp --set robot.urdf=" + (dir / "none.urdf").string(), {"'robot.urdf'", "none.urdf"}, out);
  const std::string bad = write(dir / "broken.urdf", "<robot name='r'><link name='a'></robot>");
  expect_bad_input("run rod_chirp --set robot.urdf=" + bad, {"broken.urdf", "malformed URDF"}, out);
  std::string urdf = read(shipped("assets/rod/rod.urdf"));
  for (size_t at; (at = urdf.find("\"meshes/")) != std::string::npos;) urdf.replace(at + 1, 7, shipped("assets/rod/meshes/"));
  urdf.replace(urdf.find("tip_weight.stl"), 14, "no_such_weight.stl");
  const std::string missing_mesh = write(dir / "missing_mesh.urdf", urdf);
  expect_bad_input("run rod_chirp --set robot.urdf=" + missing_mesh, {"missing_mesh.urdf", "link 'tip'", "no_such_weight.stl"}, out);
}

TEST(Cli, SimulationFailureExitsThreeAndWritesNothing) {
  const fs::path out = scratch("diverge") / "out";
  const Result r = phdlab("run rod_chirp --quiet --set controller.phd.k=1e8 --set sim.duration_s=3 --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("rod_joint"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, RunWritesTheOutputsAndIsDeterministic) {
  const fs::path dir = scratch("good");
  const std::string args = "run rod_chirp --quiet --set sim.duration_s=10 --set sensor.q_noise_rad=1e-4 --seed 5 --out ";
  const Result a = phdlab(args + (dir / "a").string());
  ASSERT_EQ(a.status, 0) << a.output;
  const Result b = phdlab(args + (dir / "b").string());
  ASSERT_EQ(b.status, 0) << b.output;
  for (const char* f : {"summary.json", "experiment.toml", "phd_m0.66kg/timeseries.csv", "phd_m0.66kg/frf.csv",
                        "pd_m4.56kg/loops.csv", "pd_m4.56kg/cycles.csv"}) {
    EXPECT_TRUE(fs::exists(dir / "a" / f)) << f;
  }
  EXPECT_EQ(read(dir / "a" / "summary.json"), read(dir / "b" / "summary.json"));
  const auto summary = nlohmann::json::parse(read(dir / "a" / "summary.json"));
  ASSERT_EQ(summary["cases"].size(), 4u);
  for (const auto& c : summary["cases"]) {
    for (const char* key : {"name", "controller", "tip_mass_kg", "inertia_kgm2", "zeta_frf", "zeta_loop", "fit"}) {
      EXPECT_TRUE(c.contains(key)) << key;
    }
    for (const char* key : {"k", "J", "b", "h"}) EXPECT_TRUE(c["fit"].contains(key)) << key;
  }
  EXPECT_EQ(summary["seed"], 5);
  // The resolved file is a complete experiment: running it again gives the same numbers.
  const Result c = phdlab("run " + (dir / "a" / "experiment.toml").string() + " --quiet --out " + (dir / "c").string());
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_EQ(read(dir / "a" / "summary.json"), read(dir / "c" / "summary.json"));
  // An earlier PHD Lab output is replaced; anything else is refused.
  EXPECT_EQ(phdlab(args + (dir / "a").string()).status, 0);
  write(dir / "precious" / "thesis.tex", "do not delete");
  EXPECT_EQ(phdlab(args + (dir / "precious").string()).status, 2);
  EXPECT_TRUE(fs::exists(dir / "precious" / "thesis.tex"));
}

}  // namespace
