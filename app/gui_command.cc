#include "app/gui_command.h"

#include "experiments/config.h"
#include "experiments/rod_session.h"
#include "physics/errors.h"

namespace phd::app {

std::unique_ptr<exp::Session> open_gui_session(const std::string& name_or_path, const exp::RunOptions& options) {
  const std::string path = exp::resolve_experiment(name_or_path);
  // The kind as the file (with --set) says; the rod session's own reader checks everything else.
  exp::Config config = exp::Config::load_file(path, options.overrides);
  const std::string kind = config.get_choice("kind", exp::runner_kinds());
  if (kind != "rod") {
    throw InputError(path + ": kind \"" + kind + "\": the gui opens rod experiments so far (DRACO sessions are not "
                     "merged yet); use `phdlab run` or `phdlab snapshot`");
  }
  return exp::open_rod_session(path, options);
}

}  // namespace phd::app
