// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/sweep_slurm.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "experiments/sweep_run.h"
#include "physics/errors.h"
#include "physics/output_file.h"

namespace fs = std::filesystem;

namespace phd::exp {
namespace {

constexpr std::size_t kDefaultMaxArraySize = 1001;  // Slurm's default MaxArraySize

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs a shell command; its stdout and stderr, and its exit status (-1 when it could not start).
int run_command(const std::string& cmd, std::string& output) {
  output.clear();
  FILE* p = popen((cmd + " 2>&1 </dev/null").c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) output += buf.data();
  const int raw = pclose(p);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

std::string first_line(std::string text) {
  const auto nl = text.find('\n');
  if (nl != std::string::npos) text.resize(nl);
  return text;
}

// MaxArraySize from `scontrol show config`, or Slurm's default when scontrol cannot say.
std::size_t max_array_size() {
  std::string out;
  if (run_command("scontrol show config", out) != 0) return kDefaultMaxArraySize;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) break;
    try {
      const long v = std::stol(line.substr(eq + 1));
      if (v > 0) return static_cast<std::size_t>(v);
    } catch (const std::exception&) {
    }
    break;
  }
  return kDefaultMaxArraySize;
}

// `sbatch --parsable ...`: the job id (the part before ";cluster").
std::string sbatch(const std::string& args) {
  std::string out;
  const int status = run_command("sbatch --parsable " + args, out);
  if (status != 0) {
    throw InputError("sbatch " + (status < 0 ? std::string("could not be started") : "failed (exit " + std::to_string(status) + ")") +
                     ": " + first_line(out) + (status == 127 ? " (is Slurm's client installed and on PATH?)" : ""));
  }
  std::string id = first_line(out);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw InputError("sbatch --parsable printed '" + first_line(out) + "', expected a job id");
  }
  return id;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("phdlab") : p.string();
}

std::string sbatch_header(const SlurmOptions& o) {
  std::string h;
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) h += "#SBATCH --time=" + o.time + "\n";
  for (const auto& a : o.sbatch_args) h += "#SBATCH " + a + "\n";
  return h;
}

void check_option_text(const std::string& what, const std::string& text) {
  if (text.find_first_of("\n\r") != std::string::npos) throw InputError(what + ": expected one line, got a newline");
}

}  // namespace

std::string array_ranges(const std::vector<std::size_t>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(ids[i]);
    if (j > i) {
      out += '-';
      out += std::to_string(ids[j]);
    }
    i = j + 1;
  }
  return out;
}

std::string sweep_sbatch_script(const SweepSpec& spec, const SlurmOptions& o, const std::string& phdlab,
                                const std::string& sweep_path, const std::string& dir, std::size_t tasks) {
  const std::size_t k = static_cast<std::size_t>(o.runs_per_task), n = spec.points.size();
  std::string s = "#!/bin/bash\n";
  s += "# phdlab sweep submit: task t runs points t*" + std::to_string(k) + " .. t*" + std::to_string(k) + "+" +
       std::to_string(k - 1) + " of " + spec.name + " (" + std::to_string(n) + " points).\n";
  s += "# Submitted with --array and PHDLAB_TASK_OFFSET on sbatch's command line (above MaxArraySize the\n";
  s += "# tasks are split over several arrays); a point already complete in the folder is skipped.\n";
  s += "#SBATCH --job-name=phdlab-" + spec.name + "\n";
  s += "#SBATCH --array=0-" + std::to_string(tasks - 1) + (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "") + "\n";
  s += "#SBATCH --output=" + dir + "/slurm/logs/%A_%a.out\n";
  s += "#SBATCH --requeue\n";
  s += sbatch_header(o);
  s += "set -u\n";
  s += "task=$(( ${PHDLAB_TASK_OFFSET:-0} + SLURM_ARRAY_TASK_ID ))\n";
  s += "first=$(( task * " + std::to_string(k) + " ))\n";
  s += "last=$(( first + " + std::to_string(k - 1) + " ))\n";
  s += "if [ \"$last\" -gt " + std::to_string(n - 1) + " ]; then last=" + std::to_string(n - 1) + "; fi\n";
  s += "exec " + shell_quote(phdlab) + " sweep run " + shell_quote(sweep_path) + " --out " + shell_quote(dir) +
       " --index \"$first-$last\" --rerun-failed --quiet --jobs \"${SLURM_CPUS_PER_TASK:-1}\"\n";
  return s;
}

std::string collect_sbatch_script(const SweepSpec& spec, const SlurmOptions& o, const std::string& phdlab,
                                  const std::string& sweep_path, const std::string& dir) {
  std::string s = "#!/bin/bash\n";
  s += "# phdlab sweep submit: joins the points of " + spec.name + " once the array is over (afterany).\n";
  s += "#SBATCH --job-name=phdlab-" + spec.name + "-collect\n";
  s += "#SBATCH --output=" + dir + "/slurm/logs/collect-%j.out\n";
  s += sbatch_header(o);
  s += "exec " + shell_quote(phdlab) + " sweep collect " + shell_quote(dir) + " --sweep " + shell_quote(sweep_path) + "\n";
  return s;
}

SlurmSubmission submit_sweep(const SweepSpec& spec, const SlurmOptions& o) {
  check_option_text("--partition", o.partition);
  check_option_text("--time", o.time);
  for (const auto& a : o.sbatch_args) check_option_text("--sbatch-arg", a);
  if (o.out_dir.empty()) throw InputError("--out: expected a folder path, got an empty string");
  check_sweep_dir(spec, o.out_dir);
  std::error_code ec;
  fs::create_directories(fs::path(o.out_dir) / "slurm" / "logs", ec);
  if (ec) throw InputError("--out " + o.out_dir + ": cannot create the folder (" + ec.message() + ")");
  const std::string dir = fs::absolute(o.out_dir).lexically_normal().string();
  const std::string sweep_path = fs::absolute(spec.path).lexically_normal().string();
  const fs::path manifest = fs::path(dir) / "manifest.csv";
  if (!fs::exists(manifest, ec)) write_file_atomically(manifest.string(), manifest_csv(spec), "--out");

  // The tasks with a point missing or failed.
  SlurmSubmission sub;
  const std::size_t k = static_cast<std::size_t>(o.runs_per_task), n = spec.points.size();
  const std::size_t tasks = (n + k - 1) / k;
  std::size_t incomplete = 0;
  for (std::size_t t = 0; t < tasks; ++t) {
    bool todo = false;
    for (std::size_t i = t * k; i < std::min(n, (t + 1) * k); ++i) {
      if (point_status(dir, spec.points[i]) != "ok") {
        todo = true;
        ++incomplete;
      }
    }
    if (todo) sub.tasks.push_back(t);
  }

  const std::string phdlab = self_executable();
  const fs::path slurm = fs::path(dir) / "slurm";
  write_file_atomically((slurm / "sweep.sbatch").string(), sweep_sbatch_script(spec, o, phdlab, sweep_path, dir, tasks),
                        "--out");
  write_file_atomically((slurm / "collect.sbatch").string(), collect_sbatch_script(spec, o, phdlab, sweep_path, dir),
                        "--out");
  sub.report.push_back("wrote " + (slurm / "sweep.sbatch").string() + " and " + (slurm / "collect.sbatch").string());
  if (sub.tasks.empty()) {
    sub.report.push_back("nothing to submit: all " + std::to_string(n) + " points of " + spec.name + " are complete in " + dir);
    return sub;
  }
  sub.report.push_back(std::to_string(incomplete) + " of " + std::to_string(n) + " points to run in " +
                       std::to_string(sub.tasks.size()) + " array tasks of " + std::to_string(k) + " points");
  if (o.dry_run) {
    sub.report.push_back("dry run: would submit --array=" + array_ranges(sub.tasks) +
                         (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : ""));
    return sub;
  }

  // One array per MaxArraySize block of task ids, each with its offset.
  const std::size_t max_size = max_array_size();
  const std::string throttle = o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "";
  for (std::size_t at = 0; at < sub.tasks.size();) {
    const std::size_t offset = sub.tasks[at] / max_size * max_size;
    std::vector<std::size_t> ids;
    for (; at < sub.tasks.size() && sub.tasks[at] < offset + max_size; ++at) ids.push_back(sub.tasks[at] - offset);
    const std::string id = sbatch("--array=" + array_ranges(ids) + throttle + " --export=ALL,PHDLAB_TASK_OFFSET=" +
                                  std::to_string(offset) + " " + shell_quote((slurm / "sweep.sbatch").string()));
    sub.array_job_ids.push_back(id);
    sub.report.push_back("submitted array job " + id + " (tasks " + array_ranges(ids) + ", offset " + std::to_string(offset) + ")");
  }
  std::string dependency = "afterany";
  for (const auto& id : sub.array_job_ids) dependency += ":" + id;
  sub.collect_job_id.push_back(sbatch("--dependency=" + dependency + " " + shell_quote((slurm / "collect.sbatch").string())));
  sub.report.push_back("submitted collect job " + sub.collect_job_id.back() + " (" + dependency + ")");
  return sub;
}

}  // namespace phd::exp
