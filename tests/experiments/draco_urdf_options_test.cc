// SPDX-License-Identifier: BSD-3-Clause
// The DRACO experiments load their URDF with the keys the rod has too: robot.repair_inertia (named in the
// refusal) and robot.package_path (relative folders are the experiment file's), for every load.
#include "experiments/draco_spec.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "experiments/experiment.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

TEST(DracoUrdfOptions, PackagePathIsTheExperimentsFolderRelativeAndRepairIsNamed) {
  const std::string file = resolve_experiment("draco_stand");
  // Given on the command line (an override), a relative entry is the current directory's; recorded
  // absolute in the resolved experiment, which then runs the same from its output folder.
  Config c = Config::load_file(file, {"robot.package_path=[\"pkgs\", \"/opt/robots\"]", "robot.repair_inertia=true"});
  const DracoSpec spec = read_draco_spec(c);
  const physics::UrdfLoadOptions opt = draco_urdf_options(spec);
  const fs::path folder = fs::path(file).parent_path();
  ASSERT_EQ(opt.package_path.size(), 2u);
  EXPECT_EQ(opt.package_path[0], (fs::current_path() / "pkgs").string());
  EXPECT_EQ(opt.package_path[1], "/opt/robots");
  EXPECT_NE(c.resolved_toml().find("package_path = [\"" + (fs::current_path() / "pkgs").string() + "\", \"/opt/robots\"]"),
            std::string::npos)
      << c.resolved_toml();
  // A sweep gives its own folder for its [set] paths.
  Config in_sweep = Config::load_file(file, {"robot.package_path=[\"pkgs\"]"}, "/srv/sweeps");
  EXPECT_EQ(draco_urdf_options(read_draco_spec(in_sweep)).package_path[0], "/srv/sweeps/pkgs");
  EXPECT_TRUE(opt.repair_inertia);
  EXPECT_EQ(opt.repair_key, "robot.repair_inertia");
  EXPECT_FALSE(opt.load_meshes);
  ASSERT_FALSE(opt.data_roots.empty());
  EXPECT_EQ(opt.data_roots[0], folder.string());
}

TEST(DracoUrdfOptions, AShippedFileSearchesNoExtraPackageFolders) {
  Config c = Config::load_file(resolve_experiment("draco_stand"));
  const DracoSpec spec = read_draco_spec(c);
  EXPECT_TRUE(draco_urdf_options(spec).package_path.empty());
  EXPECT_FALSE(draco_urdf_options(spec).repair_inertia);
}

}  // namespace
}  // namespace phd::exp
