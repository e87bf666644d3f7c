// SPDX-License-Identifier: BSD-3-Clause
// The rod key table is the reader's one source: every key of the shipped rod files has an entry, and
// the reader refuses a value just outside each constant bound with the table's range.
#include "experiments/rod_keys.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "experiments/experiment.h"
#include "experiments/media.h"
#include "experiments/rod_media.h"
#include "experiments/rod_spec.h"
#include "tests/experiments/key_table_checks.h"

namespace phd::exp {
namespace {

std::string shipped(const std::string& name) { return data_dir() + "/experiments/" + name + ".toml"; }

// Reads a rod file as the runner and the session do.
void read_rod_file(const std::string& path, const std::vector<std::string>& overrides) {
  Config c = Config::load_file(path, overrides);
  for (const char* key : {"name", "description", "kind"}) c.text(rod_keys(), key, {.def = std::string("rod")});
  c.integer(rod_keys(), "seed");
  read_rod_spec(c);
  read_media_spec(c, rod_keys(), rod_media_defaults());
  c.check_unknown_keys();
}

TEST(RodKeys, EveryKeyOfTheShippedRodFilesIsInTheTable) {
  for (const char* name : {"rod_chirp", "rod_step", "rod_hardware"}) testing::expect_file_keys_in_table(rod_keys(), shipped(name));
}

TEST(RodKeys, EveryEntryHasAUnitOrIsDimensionlessAndTheMediaKeysAreIncluded) {
  const KeyTable& t = rod_keys();
  EXPECT_EQ(t.at("sim.dt_s").unit, "s");
  EXPECT_EQ(t.at("controller.pd.b").unit, "N m s/rad");
  EXPECT_EQ(t.at("render.torque_arrow_m_per_Nm").unit, "m/(N m)");
  EXPECT_EQ(t.find("render.push_arrow_m_per_N"), nullptr) << "DRACO's arrow key";
  EXPECT_EQ(t.at("controller.x.beta").range_text(), "[0, 1)");
  EXPECT_NE(t.to_text().find("controller.<name>.eta"), std::string::npos);
}

TEST(RodKeys, TheReaderEnforcesTheTablesBounds) {
  const auto probe = [](const KeySpec& k) -> testing::BoundProbe {
    const std::string& key = k.key;
    if (key == "controller.<name>.epsilon") return {};  // the shipped PHD tables give beta: "either, not both"
    if (key == "controller.<name>.b") return {"controller.pd.b", {}};
    if (key == "controller.<name>.k") return {"controller.pd.k", {}};
    if (key == "controller.<name>.lambda") return {"controller.phd.lambda", {"controller.phd.type=\"hyperbola\""}};
    if (key == "controller.<name>.eta") return {"controller.phd.eta", {"controller.phd.type=\"reid\""}};
    if (key.rfind("controller.<name>.", 0) == 0) return {"controller.phd." + key.substr(18), {}};
    if (key == "render.msaa_samples") return {key, {"render.antialiasing=\"msaa\""}};
    if (key == "render.camera.orbit_period_s") return {key, {"render.camera.mode=\"orbit\""}};
    if (key == "render.camera.case") return {key, {"render.camera.mode=\"track\""}};
    return {key, {}};
  };
  testing::expect_reader_enforces_table_bounds(rod_keys(), probe, [](const std::vector<std::string>& o) {
    read_rod_file(shipped("rod_chirp"), o);
  });
}

TEST(RodKeys, AShippedFileReadsWithoutError) {
  for (const char* name : {"rod_chirp", "rod_step", "rod_hardware"}) EXPECT_NO_THROW(read_rod_file(shipped(name), {})) << name;
}

}  // namespace
}  // namespace phd::exp
