// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/script.h"

#include <filesystem>
#include <toml++/toml.h>

#include "physics/errors.h"

namespace phd::gui {
namespace {

// The step's one action key, and what each kind expects.
ScriptStep read_step(const toml::table& t, const std::string& where) {
  static const char* const kKinds[] = {"set", "input", "match", "wait", "press", "ticks", "frames", "wait_file", "screenshot",
                                       "window_screenshot", "state", "save", "open", "quit"};
  std::string kind;
  for (const char* k : kKinds) {
    if (!t.contains(k)) continue;
    if (!kind.empty()) throw InputError(where + ": has both '" + kind + "' and '" + k + "'; one action per step");
    kind = k;
  }
  if (kind.empty()) {
    throw InputError(where + ": expected one of set, input, match, wait, press, ticks, frames, wait_file, screenshot, "
                     "window_screenshot, state, save, open, quit");
  }
  for (const auto& [key, node] : t) {
    const std::string_view k = key.str();
    const bool allowed = k == kind || (kind == "set" && k == "value") ||
                         (kind == "input" && (k == "args" || k == "case")) || ((kind == "wait_file" || kind == "wait") && k == "timeout_s") ||
                         (kind == "screenshot" && (k == "width" || k == "height" || k == "camera"));
    if (!allowed) throw InputError(where + ": unknown key '" + std::string(k) + "' in a '" + kind + "' step");
  }
  auto text = [&](const char* key) {
    const auto v = t[key].value<std::string>();
    if (!v || v->empty()) throw InputError(where + ": '" + key + "' expects a non-empty string");
    return *v;
  };
  auto count = [&](const char* key) {
    const auto v = t[key].value<std::int64_t>();
    if (!v || *v < 1 || *v > 100'000'000) throw InputError(where + ": '" + key + "' expects an integer in [1, 1e8]");
    return *v;
  };
  ScriptStep s;
  if (kind == "set") {
    s.kind = ScriptStep::Kind::kSet;
    s.key = text("set");
    if (!t.contains("value")) throw InputError(where + ": a 'set' step needs 'value' (the value as TOML text)");
    s.value = text("value");
  } else if (kind == "wait") {
    if (text("wait") != "identify") throw InputError(where + ": 'wait' expects \"identify\"");
    s.kind = ScriptStep::Kind::kWaitIdentify;
    if (t.contains("timeout_s")) {
      const auto v = t["timeout_s"].value<double>();
      if (!v || !(*v > 0.0 && *v <= 3600.0)) throw InputError(where + ": 'timeout_s' expects a number in (0, 3600]");
      s.timeout_s = *v;
    }
  } else if (kind == "match") {
    s.kind = ScriptStep::Kind::kMatch;
    s.key = text("match");
  } else if (kind == "input") {
    s.kind = ScriptStep::Kind::kInput;
    s.key = text("input");
    if (t.contains("args")) {
      const toml::table* args = t["args"].as_table();
      if (args == nullptr) throw InputError(where + ": 'args' expects a table of numbers, e.g. { f_hz = 1.0 }");
      for (const auto& [name, node] : *args) {
        const auto v = node.value<double>();
        if (!v) throw InputError(where + ": args." + std::string(name.str()) + " expects a number");
        s.args[std::string(name.str())] = *v;
      }
    }
    if (t.contains("case")) {
      const auto v = t["case"].value<std::int64_t>();
      if (!v || *v < 0 || *v > 1000) throw InputError(where + ": 'case' expects a case index (an integer from 0)");
      s.case_index = static_cast<int>(*v);
    }
  } else if (kind == "press") {
    s.kind = ScriptStep::Kind::kPress;
    const std::string name = text("press");
    const auto a = action_named(name);
    if (!a) {
      std::string names;
      for (const ControlInfo& c : controls()) names += (names.empty() ? "" : ", ") + std::string(c.name);
      throw InputError(where + ": unknown control '" + name + "' (expected one of " + names + ")");
    }
    s.action = *a;
  } else if (kind == "ticks" || kind == "frames") {
    s.kind = kind == "ticks" ? ScriptStep::Kind::kTicks : ScriptStep::Kind::kFrames;
    s.count = count(kind.c_str());
  } else if (kind == "wait_file") {
    s.kind = ScriptStep::Kind::kWaitFile;
    s.path = text("wait_file");
    if (t.contains("timeout_s")) {
      const auto v = t["timeout_s"].value<double>();
      if (!v || !(*v > 0.0 && *v <= 3600.0)) throw InputError(where + ": 'timeout_s' expects a number in (0, 3600]");
      s.timeout_s = *v;
    }
  } else if (kind == "screenshot" || kind == "window_screenshot" || kind == "state" || kind == "save" ||
             kind == "open") {
    s.kind = kind == "screenshot" ? ScriptStep::Kind::kScreenshot
             : kind == "state"    ? ScriptStep::Kind::kState
             : kind == "save"     ? ScriptStep::Kind::kSave
             : kind == "open"     ? ScriptStep::Kind::kOpen
                                  : ScriptStep::Kind::kWindowScreenshot;
    s.path = text(kind.c_str());
    if (t.contains("width") || t.contains("height")) {
      const auto w = t["width"].value<std::int64_t>(), h = t["height"].value<std::int64_t>();
      if (!w || !h || *w < 16 || *h < 16 || *w > 8192 || *h > 8192) {
        throw InputError(where + ": 'width' and 'height' expect integers in [16, 8192], both given");
      }
      s.width = static_cast<int>(*w), s.height = static_cast<int>(*h);
    }
    if (t.contains("camera")) {
      if (t["camera"].value<std::string>() != "experiment") throw InputError(where + ": 'camera' expects \"experiment\"");
      s.experiment_camera = true;
    }
  } else {
    const auto v = t["quit"].value<bool>();
    if (!v || !*v) throw InputError(where + ": 'quit' expects true");
    s.kind = ScriptStep::Kind::kQuit;
  }
  return s;
}

}  // namespace

std::vector<ScriptStep> read_script(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": --script: no such file");
  toml::table doc;
  try {
    doc = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  for (const auto& [key, node] : doc) {
    if (key.str() != "step") throw InputError(path + ": unknown top-level key '" + std::string(key.str()) + "' (expected [[step]] tables)");
  }
  const toml::array* steps = doc["step"].as_array();
  if (steps == nullptr || steps->empty()) throw InputError(path + ": expected at least one [[step]] table");
  std::vector<ScriptStep> out;
  for (std::size_t i = 0; i < steps->size(); ++i) {
    const toml::table* t = (*steps)[i].as_table();
    const int line = static_cast<int>((*steps)[i].source().begin.line);
    const std::string where = path + ": step " + std::to_string(i + 1) + " (line " + std::to_string(line) + ")";
    if (t == nullptr) throw InputError(where + ": expected a table");
    ScriptStep s = read_step(*t, where);
    s.line = line;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace phd::gui
