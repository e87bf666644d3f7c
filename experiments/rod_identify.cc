// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_identify.h"

#include "experiments/config.h"
#include "experiments/media.h"
#include "experiments/media_keys.h"
#include "experiments/rod_keys.h"
#include "experiments/rod_session.h"
#include "experiments/rod_summary.h"

namespace phd::exp {

std::vector<RodIdentifiedCase> identify_rod(const std::string& resolved_toml, const std::string& source,
                                            const std::function<bool(int, int)>& progress) {
  // Stage 1: the file as the batch reads it, excited by a chirp (the keys' defaults when it had none).
  Config c = Config::load_string(resolved_toml, source);
  if (c.text(rod_keys(), "excitation.type") != "chirp") c = Config::load_string(resolved_toml, source, {"excitation.type=\"chirp\""});
  const KeyTable& t = rod_keys();
  c.text(t, "name", {.def = std::string("identify")});
  c.text(t, "description");
  c.text(t, "kind");
  const auto seed = static_cast<std::uint64_t>(c.integer(t, "seed"));
  RodSpec spec = read_rod_spec(c);
  read_media_spec(c, t, rod_media_defaults());
  c.check_unknown_keys();
  const int total = static_cast<int>(spec.cases.size());
  if (!progress(0, total)) return {};
  resolve_matched_damping(spec, seed);
  // Stage 2: every case simulated and analysed as `phdlab run` does (FRF, eq. 13 fit).
  std::vector<RodIdentifiedCase> out;
  for (int i = 0; i < total; ++i) {
    if (i > 0 && !progress(i, total)) return {};
    const RodCase& rc = spec.cases[static_cast<std::size_t>(i)];
    RodCaseResult r;
    RodSignals sig = simulate_rod_case(spec, rc, load_rod_model(spec, rc.tip_mass_kg), seed * 1000 + static_cast<std::uint64_t>(i),
                                       RodRecording{}, r);
    analyse_rod_case(spec, rc, sig, r, nullptr);
    if (!r.frf || !r.fit) continue;
    out.push_back({rc.name, r.inertia_kgm2, std::move(*r.frf), *r.fit});
  }
  if (!progress(total, total)) return {};
  return out;
}

}  // namespace phd::exp
