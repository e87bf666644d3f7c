// SPDX-License-Identifier: BSD-3-Clause
#include "physics/urdf_check.h"

#include <tinyxml2.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

#include "physics/errors.h"

namespace phd::physics {
namespace {

enum class Sign { Any, NonNegative, Positive, UnitInterval };

struct Context {
  const std::string& path;
  std::string owner;  // "link 'rod'" or "joint 'pivot'"

  [[noreturn]] void fail(const tinyxml2::XMLElement* e, const std::string& element, const std::string& what) const {
    std::string where = path;
    if (e != nullptr && e->GetLineNum() > 0) where += ":" + std::to_string(e->GetLineNum());
    throw InputError(where + ": " + (owner.empty() ? std::string() : owner + " ") + element + ": " + what);
  }
};

// Whitespace-separated numbers, each parsed whole (no trailing text, no "nan" or "inf").
bool parse_numbers(const char* text, std::vector<double>& out) {
  out.clear();
  const char* p = text;
  const char* end = text + std::strlen(text);
  for (;;) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
    if (p == end) return true;
    const char* q = p;
    while (q < end && !(*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r')) ++q;
    const char* first = *p == '+' ? p + 1 : p;  // from_chars takes no leading '+'
    double v = 0.0;
    const auto r = std::from_chars(first, q, v);
    if (r.ec != std::errc() || r.ptr != q || !std::isfinite(v)) return false;
    out.push_back(v);
    p = q;
  }
}

std::string sign_text(Sign s) {
  switch (s) {
    case Sign::NonNegative: return " >= 0";
    case Sign::Positive: return " > 0";
    case Sign::UnitInterval: return " in [0, 1]";
    case Sign::Any: break;
  }
  return "";
}

bool sign_ok(double v, Sign s) {
  switch (s) {
    case Sign::NonNegative: return v >= 0.0;
    case Sign::Positive: return v > 0.0;
    case Sign::UnitInterval: return v >= 0.0 && v <= 1.0;
    case Sign::Any: break;
  }
  return true;
}

// Checks attribute `attr` of e: `count` finite numbers with the sign s. required: must be present.
void check_numbers(const Context& cx, const tinyxml2::XMLElement* e, const std::string& element, const char* attr,
                   int count, Sign s, bool required) {
  const char* text = e->Attribute(attr);
  if (text == nullptr) {
    if (required) cx.fail(e, "<" + element + ">", "missing attribute '" + std::string(attr) + "'");
    return;
  }
  std::vector<double> v;
  const std::string expected = count == 1 ? "a finite number" + sign_text(s)
                                          : std::to_string(count) + " finite numbers" + sign_text(s);
  const std::string got = std::string(", got \"") + text + "\"";
  if (!parse_numbers(text, v) || static_cast<int>(v.size()) != count) {
    cx.fail(e, "<" + element + " " + attr + ">", "expected " + expected + got);
  }
  for (double x : v) {
    if (!sign_ok(x, s)) cx.fail(e, "<" + element + " " + attr + ">", "expected " + expected + got);
  }
}

void check_origin(const Context& cx, const tinyxml2::XMLElement* parent, const std::string& prefix) {
  for (auto* o = parent->FirstChildElement("origin"); o != nullptr; o = o->NextSiblingElement("origin")) {
    check_numbers(cx, o, prefix + "origin", "xyz", 3, Sign::Any, false);
    check_numbers(cx, o, prefix + "origin", "rpy", 3, Sign::Any, false);
  }
}

void check_inertial(const Context& cx, const tinyxml2::XMLElement* in) {
  check_origin(cx, in, "inertial><");
  const auto* mass = in->FirstChildElement("mass");
  if (mass == nullptr) cx.fail(in, "<inertial>", "missing <mass value=...>");
  check_numbers(cx, mass, "inertial><mass", "value", 1, Sign::NonNegative, true);
  const auto* inertia = in->FirstChildElement("inertia");
  if (inertia == nullptr) cx.fail(in, "<inertial>", "missing <inertia ixx=... izz=...>");
  for (const char* a : {"ixx", "iyy", "izz"}) check_numbers(cx, inertia, "inertial><inertia", a, 1, Sign::NonNegative, true);
  for (const char* a : {"ixy", "ixz", "iyz"}) check_numbers(cx, inertia, "inertial><inertia", a, 1, Sign::Any, true);
}

void check_geometry(const Context& cx, const tinyxml2::XMLElement* shape, const std::string& kind) {
  check_origin(cx, shape, kind + "><");
  const auto* g = shape->FirstChildElement("geometry");
  if (g == nullptr) cx.fail(shape, "<" + kind + ">", "missing <geometry>");
  const auto* s = g->FirstChildElement();
  if (s == nullptr) cx.fail(g, "<" + kind + "><geometry>", "expected <box>, <cylinder>, <sphere> or <mesh> inside");
  const std::string type = s->Name();
  const std::string el = kind + "><geometry><" + type;
  if (type == "box") {
    check_numbers(cx, s, el, "size", 3, Sign::Positive, true);
  } else if (type == "cylinder") {
    check_numbers(cx, s, el, "radius", 1, Sign::Positive, true);
    check_numbers(cx, s, el, "length", 1, Sign::Positive, true);
  } else if (type == "sphere") {
    check_numbers(cx, s, el, "radius", 1, Sign::Positive, true);
  } else if (type == "mesh") {
    const char* f = s->Attribute("filename");
    if (f == nullptr || *f == '\0') cx.fail(s, "<" + el + ">", "missing attribute 'filename'");
    check_numbers(cx, s, el, "scale", 3, Sign::Positive, false);
  } else {
    cx.fail(s, "<" + el + ">", "unknown geometry (expected box, cylinder, sphere or mesh)");
  }
  if (kind == "visual") {
    for (auto* m = shape->FirstChildElement("material"); m != nullptr; m = m->NextSiblingElement("material")) {
      if (const auto* c = m->FirstChildElement("color")) check_numbers(cx, c, "visual><material><color", "rgba", 4, Sign::UnitInterval, false);
    }
  }
}

void check_link(const Context& cx, const tinyxml2::XMLElement* link) {
  const auto* in = link->FirstChildElement("inertial");
  if (in != nullptr) {
    if (in->NextSiblingElement("inertial") != nullptr) cx.fail(in, "<inertial>", "more than one <inertial>");
    check_inertial(cx, in);
  }
  for (auto* v = link->FirstChildElement("visual"); v != nullptr; v = v->NextSiblingElement("visual")) check_geometry(cx, v, "visual");
  for (auto* c = link->FirstChildElement("collision"); c != nullptr; c = c->NextSiblingElement("collision")) {
    check_geometry(cx, c, "collision");
  }
}

void check_joint(const Context& cx, const tinyxml2::XMLElement* joint) {
  check_origin(cx, joint, "");
  for (const std::string end : {"parent", "child"}) {
    const auto* e = joint->FirstChildElement(end.c_str());
    if (e == nullptr || e->Attribute("link") == nullptr) {
      std::string element = "<", expected = "missing (expected <";
      element.append(end).append(">");
      expected.append(end).append(" link=\"...\"/>)");
      cx.fail(joint, element, expected);
    }
  }
  if (const auto* a = joint->FirstChildElement("axis")) check_numbers(cx, a, "axis", "xyz", 3, Sign::Any, false);
  if (const auto* l = joint->FirstChildElement("limit")) {
    check_numbers(cx, l, "limit", "lower", 1, Sign::Any, false);
    check_numbers(cx, l, "limit", "upper", 1, Sign::Any, false);
    check_numbers(cx, l, "limit", "effort", 1, Sign::NonNegative, false);
    check_numbers(cx, l, "limit", "velocity", 1, Sign::NonNegative, false);
  }
  if (const auto* d = joint->FirstChildElement("dynamics")) {
    check_numbers(cx, d, "dynamics", "damping", 1, Sign::NonNegative, false);
    check_numbers(cx, d, "dynamics", "friction", 1, Sign::NonNegative, false);
  }
  if (const auto* c = joint->FirstChildElement("calibration")) {
    check_numbers(cx, c, "calibration", "rising", 1, Sign::Any, false);
    check_numbers(cx, c, "calibration", "falling", 1, Sign::Any, false);
  }
  if (const auto* m = joint->FirstChildElement("mimic")) {
    check_numbers(cx, m, "mimic", "multiplier", 1, Sign::Any, false);
    check_numbers(cx, m, "mimic", "offset", 1, Sign::Any, false);
  }
  if (const auto* s = joint->FirstChildElement("safety_controller")) {
    for (const char* a : {"soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"}) {
      check_numbers(cx, s, "safety_controller", a, 1, Sign::Any, false);
    }
  }
}

}  // namespace

void check_urdf_xml(const std::string& text, const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    std::string msg = doc.ErrorStr() ? doc.ErrorStr() : "parse failed";
    for (char& ch : msg) {
      if (ch == '\n' || ch == '\r') ch = ' ';
    }
    throw InputError(path + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed URDF (not well-formed XML): " + msg);
  }
  const auto* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw InputError(path + ": malformed URDF: no <robot> element");
  for (auto* e = robot->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag != "link" && tag != "joint") continue;
    const char* name = e->Attribute("name");
    Context cx{path, tag + " '" + (name ? name : "") + "'"};
    if (name == nullptr || *name == '\0') {
      cx.owner = tag;
      cx.fail(e, "<" + tag + ">", "missing attribute 'name'");
    }
    if (tag == "link") {
      check_link(cx, e);
    } else {
      check_joint(cx, e);
    }
  }
}

}  // namespace phd::physics
