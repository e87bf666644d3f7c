// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the experiment reader, as `phdlab run FILE --set ...` reads a file before simulating.
//
// Input: TOML text, then up to four `--set` strings, separated by NUL bytes. The file is read through
// Config::load_string and the same readers run_experiment uses (top-level keys, then the rod or DRACO
// spec, the [render] keys and the unknown-key check), and the resolved file is formatted. Bad input must
// give phd::InputError; any other exception, a crash or a sanitizer report is a finding, and so is an
// accepted file whose resolved form (experiment.toml of the run) does not read back as TOML.
// Relative data paths (robot.urdf) resolve in the shipped tree (or $PHDLAB_DATA_DIR).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "experiments/config.h"
#include "experiments/draco_experiment.h"
#include "experiments/draco_media.h"
#include "experiments/experiment.h"
#include "experiments/rod_experiment.h"
#include "experiments/rod_media.h"
#include "physics/errors.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> parts = phd::fuzz::split_parts(data, size, 5);
  const std::string text = parts.front();
  const std::vector<std::string> overrides(parts.begin() + 1, parts.end());
  // A file in the shipped experiments/ folder, so that paths resolve as for a shipped experiment.
  const std::string source = phd::exp::data_dir() + "/experiments/fuzz.toml";
  try {
    phd::exp::Config c = phd::exp::Config::load_string(text, source, overrides);
    c.get_string("name", std::string("fuzz"));
    c.get_string("description", std::string());
    const std::string kind = c.get_choice("kind", phd::exp::runner_kinds());
    if (c.get_int("seed", 1) < 0) c.fail("seed", "an integer >= 0");
    if (kind == "rod") {
      phd::exp::read_rod_spec(c);
      phd::exp::read_media_spec(c);
    } else if (kind == "draco") {
      phd::exp::read_draco_spec(c);
      phd::exp::read_media_spec(c, phd::exp::draco_media_defaults());
    }
    c.check_unknown_keys();
    const std::string resolved = c.resolved_toml();
    try {
      phd::exp::Config::load_string(resolved, "experiment.toml");
    } catch (const phd::InputError& e) {
      std::fprintf(stderr, "experiment_reader_fuzz: the resolved file does not read back: %s\n%s\n", e.what(),
                   resolved.c_str());
      std::abort();
    }
  } catch (const phd::InputError&) {
    // The expected outcome for bad input.
  }
  return 0;
}
