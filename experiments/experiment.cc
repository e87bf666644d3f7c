// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/experiment.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "experiments/build_info.h"
#include "physics/errors.h"

namespace fs = std::filesystem;

namespace phd::exp {

std::string find_data_dir(const char* env_data_dir, const std::string& executable) {
  if (env_data_dir != nullptr && *env_data_dir != '\0') return env_data_dir;
  if (!executable.empty()) {
    // PHDLAB_DATA_DIR_FROM_BIN: "../share/phdlab", from CMake's install directories.
    const fs::path installed = (fs::path(executable).parent_path() / PHDLAB_DATA_DIR_FROM_BIN).lexically_normal();
    std::error_code ec;
    if (fs::is_directory(installed / "experiments", ec)) return installed.string();
  }
  return PHDLAB_SOURCE_DATA_DIR;
}

std::string data_dir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);  // empty on error: no installed root
  return find_data_dir(std::getenv("PHDLAB_DATA_DIR"), self.string());
}

std::vector<ExperimentInfo> list_experiments() {
  std::vector<ExperimentInfo> out;
  const fs::path dir = fs::path(data_dir()) / "experiments";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": no such folder: the shipped experiments are missing (set PHDLAB_DATA_DIR to "
                     "the folder that holds experiments/ and assets/)");
  }
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".toml") continue;
    ExperimentInfo info;
    info.name = entry.path().stem().string();
    info.path = entry.path().string();
    try {
      const toml::table t = toml::parse_file(info.path);
      info.description = t["description"].value_or(std::string("(no description)"));
    } catch (const toml::parse_error& e) {
      info.description = "(malformed: " + std::string(e.description()) + ")";
    }
    out.push_back(info);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return out;
}

std::string resolve_experiment(const std::string& name_or_path) {
  std::error_code ec;
  // Any existing non-folder: Config::load_file refuses FIFOs and devices with a message saying so.
  if (fs::exists(name_or_path, ec) && !fs::is_directory(name_or_path, ec)) return name_or_path;
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".toml");
  if (!looks_like_path) {
    const fs::path shipped = fs::path(data_dir()) / "experiments" / (name_or_path + ".toml");
    if (fs::is_regular_file(shipped, ec)) return shipped.string();
  }
  std::string names;
  for (const auto& e : list_experiments()) names += (names.empty() ? "" : ", ") + e.name;
  if (looks_like_path) throw InputError(name_or_path + ": cannot open experiment file");
  throw InputError("unknown experiment '" + name_or_path + "': not a file and not a shipped experiment (shipped: " +
                   names + ")");
}

namespace {

// The experiment file's folder, absolute ("my.toml" has the current directory's).
fs::path source_folder(const Config& config) {
  const fs::path parent = fs::path(config.source()).parent_path();
  return fs::absolute(parent.empty() ? fs::path(".") : parent).lexically_normal();
}

}  // namespace

std::vector<std::string> read_package_path(Config& config, const KeyTable& table) {
  std::vector<std::string> out;
  if (!config.has("robot.package_path")) return out;
  // Relative entries: beside the file, or where the override was given; recorded absolute, so that the
  // resolved experiment in the output folder finds them too.
  const std::optional<std::string> given_in = config.override_dir("robot.package_path");
  const fs::path base = given_in ? fs::path(*given_in) : source_folder(config);
  bool relative = false;
  for (const std::string& p : config.texts(table, "robot.package_path")) {
    relative = relative || !fs::path(p).is_absolute();
    out.push_back(fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string());
  }
  if (relative) config.record_texts("robot.package_path", out);
  return out;
}

std::vector<std::string> mesh_data_roots(const Config& config) {
  return {source_folder(config).string(), data_dir()};
}

std::string resolve_data_path(Config& config, const std::string& key, const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  // Found, but not a regular file (a FIFO would block, /dev/zero never ends): refused, naming the key.
  auto regular = [&](const fs::path& found) {
    if (!fs::is_regular_file(found, ec)) config.fail(key, "a regular file (" + found.string() + " is not one)");
    return found.string();
  };
  if (p.is_absolute()) {
    if (!fs::exists(p, ec)) config.fail(key, "an existing file (" + path + " not found)");
    return regular(p);
  }
  // A relative path from an override is the user's: the current directory's (a sweep's: its folder's)
  // first. Found there or beside the file, it is recorded absolute, so that the resolved experiment in
  // the output folder finds it too; found in the data folder it stays as written.
  std::string looked;
  if (const std::optional<std::string> given_in = config.override_dir(key)) {
    const fs::path there = (fs::path(*given_in) / p).lexically_normal();
    if (fs::exists(there, ec)) {
      config.record_text(key, regular(there));
      return there.string();
    }
    looked = there.string() + ", ";
  }
  const fs::path beside = (source_folder(config) / p).lexically_normal();
  if (fs::exists(beside, ec)) {
    config.record_text(key, regular(beside));
    return beside.string();
  }
  const fs::path in_data = fs::path(data_dir()) / p;
  if (fs::exists(in_data, ec)) return regular(in_data);
  config.fail(key, "an existing file (looked for " + looked + beside.string() + " and " + in_data.string() + ")");
}

namespace {

std::string default_out_dir(const std::string& name) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream s;
  s << "runs/" << name << "-" << std::put_time(&tm, "%Y%m%d-%H%M%S");
  return s.str();
}

}  // namespace

RunOutcome run_experiment(const std::string& name_or_path, const RunOptions& options) {
  const std::string path = resolve_experiment(name_or_path);
  std::vector<std::string> overrides = options.overrides;
  if (options.seed) overrides.push_back("seed=" + std::to_string(*options.seed));  // --seed wins over the file
  Config config = Config::load_file(path, overrides, options.overrides_dir);
  const std::string name = config.get_name("name", fs::path(path).stem().string());  // a folder name
  config.get_string("description", std::string());
  std::string kind;
  try {
    kind = config.get_choice("kind", runner_kinds());
  } catch (const InputError& e) {
    if (!std::string_view(e.what()).ends_with("got \"sweep\"")) throw;
    throw InputError(std::string(e.what()) + " (this is a sweep file: use phdlab sweep run)");
  }
  const std::int64_t seed = config.get_int("seed", 1);
  if (seed < 0) config.fail("seed", "an integer >= 0");

  std::unique_ptr<OutputDir> out;
  if (options.write_outputs && !options.check_only) {
    out = options.out_dir.empty() ? std::make_unique<OutputDir>(default_out_dir(name), OutputDir::Existing::kPickFreshName)
                                  : std::make_unique<OutputDir>(options.out_dir);
  }

  Progress progress(name, options.progress);
  RunContext ctx{config, out.get(), options, name, static_cast<std::uint64_t>(seed), progress};
  try {
    find_runner(kind)(ctx);
  } catch (const InputCheckedStop&) {
    RunOutcome checked;
    checked.resolved_toml = config.resolved_toml();
    return checked;
  } catch (const InputError& e) {
    // A write that failed inside the temporary folder (disk full...) names the real target.
    if (!out || out->temp_path().empty()) throw;
    std::string msg = e.what();
    for (size_t at; (at = msg.find(out->temp_path())) != std::string::npos;) {
      msg.replace(at, out->temp_path().size(), out->final_path());
    }
    throw InputError(msg);
  }

  RunOutcome outcome;
  outcome.summary = nlohmann::json::object();
  outcome.summary["experiment"] = name;
  outcome.summary["kind"] = kind;
  outcome.summary["seed"] = seed;
  outcome.summary["program"] = program_info();  // which phdlab made it: version and git commit
  for (auto& [k, v] : ctx.summary.items()) outcome.summary[k] = v;
  outcome.resolved_toml = config.resolved_toml();
  if (out) {
    out->write_text("experiment.toml", outcome.resolved_toml);
    out->write_text("summary.json", outcome.summary.dump(2) + "\n");
    throw_if_interrupted();
    out->commit();
    outcome.out_dir = out->final_path();
  }
  return outcome;
}

}  // namespace phd::exp
