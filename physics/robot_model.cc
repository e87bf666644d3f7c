// SPDX-License-Identifier: BSD-3-Clause
#include "physics/robot_model.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <functional>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "physics/errors.h"
#include "physics/input_file.h"
#include "physics/urdf_check.h"

namespace fs = std::filesystem;

namespace phd::physics {
namespace {

// Collects urdfdom's console_bridge messages so that a parse failure becomes one line of ours.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) {
      first_error = text;
      for (char& c : first_error) {
        if (c == '\n' || c == '\r') c = ' ';  // one line
      }
    }
  }
  std::string first_error;
};

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return t;
}

// The package.xml <name> of a folder, empty when it has none (read only far enough to find it).
std::string package_xml_name(const fs::path& folder) {
  std::error_code ec;
  const fs::path xml = folder / "package.xml";
  if (!fs::is_regular_file(xml, ec)) return {};
  std::ifstream in(xml);
  std::string text(8192, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  const auto open = text.find("<name>");
  if (open == std::string::npos) return {};
  const auto close = text.find("</name>", open);
  if (close == std::string::npos) return {};
  std::string name = text.substr(open + 6, close - open - 6);
  const auto first = name.find_first_not_of(" \t\r\n"), last = name.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? std::string() : name.substr(first, last - first + 1);
}

// Colon-separated folders of an environment variable, in order.
std::vector<fs::path> env_path_list(const char* variable) {
  std::vector<fs::path> out;
  const char* value = std::getenv(variable);
  if (value == nullptr) return out;
  std::stringstream ss(value);
  for (std::string item; std::getline(ss, item, ':');) {
    if (!item.empty()) out.emplace_back(item);
  }
  return out;
}

// Candidate folders of package `pkg` below a search root: the root itself when it is the package (by
// folder name or package.xml), root/pkg, and root's sub-folders whose package.xml names it.
void package_candidates(const fs::path& root, const std::string& pkg, std::vector<fs::path>& out) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    out.push_back(root / pkg);  // listed among the places looked
    return;
  }
  if (root.filename() == pkg || package_xml_name(root) == pkg) out.push_back(root);
  out.push_back(root / pkg);
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_directory(ec) && it->path().filename() != pkg && package_xml_name(it->path()) == pkg) {
      out.push_back(it->path());
    }
  }
}

}  // namespace

MeshLookup resolve_mesh_path(const std::string& urdf_path, const std::string& filename, const UrdfLoadOptions& options) {
  MeshLookup look;
  std::error_code ec;
  auto try_file = [&](const fs::path& p) {
    if (!look.path.empty()) return;
    look.tried.push_back(p.lexically_normal().string());
    if (fs::exists(p, ec)) look.path = look.tried.back();
  };
  const std::string file_prefix = "file://", package_prefix = "package://";
  const fs::path base = fs::path(urdf_path).parent_path();
  if (filename.rfind(package_prefix, 0) == 0) {
    const std::string rest_all = filename.substr(package_prefix.size());
    const auto slash = rest_all.find('/');
    const std::string pkg = rest_all.substr(0, slash);
    const std::string rest = slash == std::string::npos ? std::string() : rest_all.substr(slash + 1);
    std::vector<fs::path> roots;
    for (const std::string& p : options.package_path) roots.emplace_back(p);
    for (const char* var : {"PHDLAB_PACKAGE_PATH", "ROS_PACKAGE_PATH"}) {
      for (const fs::path& p : env_path_list(var)) roots.push_back(p);
    }
    std::vector<fs::path> folders;
    for (const fs::path& r : roots) package_candidates(r, pkg, folders);
    // The URDF's ancestors: a folder named pkg or whose package.xml names it (ROS and
    // example-robot-data layouts), or a folder holding such a one.
    const fs::path absolute_base = fs::absolute(base, ec);
    for (fs::path a = absolute_base; !a.empty(); a = a.parent_path()) {
      if (a.filename() == pkg || package_xml_name(a) == pkg) folders.push_back(a);
      if (a == a.parent_path()) break;
    }
    for (const fs::path& f : folders) try_file(f / rest);
    // Last, as before: the rest beside the URDF's folder and its parent (pkg/urdf + pkg/meshes).
    try_file(base / rest);
    try_file(base.parent_path() / rest);
    return look;
  }
  std::string f = filename;
  if (f.rfind(file_prefix, 0) == 0) f = f.substr(file_prefix.size());  // file:///abs or file://relative
  if (fs::path(f).is_absolute()) {
    try_file(f);
    return look;
  }
  try_file(base / f);  // relative: beside the URDF, not the working directory
  for (const std::string& root : options.data_roots) try_file(fs::path(root) / f);
  return look;
}

namespace {

// A Git LFS pointer (a small text file standing in for the real object) starts with this line.
bool is_lfs_pointer(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[64] = {};
  in.read(head, sizeof head - 1);
  return std::string(head, static_cast<std::size_t>(in.gcount())).rfind("version https://git-lfs", 0) == 0;
}

// load_mesh once per file and process (UrdfLoadOptions::validate_meshes): the files that parsed, by
// path, size and modification time, so that a file changed since is parsed again.
void validate_mesh_once(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> parsed;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto stamp = fs::last_write_time(path, ec).time_since_epoch().count();
  const std::string key = path + '\n' + std::to_string(size) + '\n' + std::to_string(stamp);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (parsed.count(key)) return;
  }
  load_mesh(path);  // the parsed mesh is dropped here
  std::lock_guard<std::mutex> lock(mutex);
  parsed.insert(key);
}

Geometry convert_geometry(const urdf::GeometrySharedPtr& g, const std::string& urdf_path,
                          const std::string& where, const UrdfLoadOptions& options) {
  if (!g) throw InputError(urdf_path + ": " + where + ": missing <geometry>");
  Geometry out;
  switch (g->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*g);
      out.kind = Geometry::Kind::Box;
      out.box_size_m = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      if ((out.box_size_m.array() <= 0.0).any()) {
        throw InputError(urdf_path + ": " + where + ": <box size> must be positive");
      }
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*g);
      out.kind = Geometry::Kind::Cylinder;
      out.radius_m = c.radius;
      out.length_m = c.length;
      if (!(c.radius > 0.0 && c.length > 0.0)) {
        throw InputError(urdf_path + ": " + where + ": <cylinder> radius and length must be positive");
      }
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*g);
      out.kind = Geometry::Kind::Sphere;
      out.radius_m = s.radius;
      if (!(s.radius > 0.0)) throw InputError(urdf_path + ": " + where + ": <sphere radius> must be positive");
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*g);
      out.kind = Geometry::Kind::Mesh;
      const MeshLookup look = resolve_mesh_path(urdf_path, m.filename, options);
      out.mesh_scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      if (!out.mesh_scale.allFinite() || (out.mesh_scale.array() == 0.0).any()) {
        throw InputError(urdf_path + ": " + where + ": <mesh scale> must be finite and non-zero");
      }
      // Checked even when the meshes are not read (they are read only when a scene is drawn), so a bad
      // path is refused before anything runs.
      if (look.path.empty()) {
        std::string tried;
        for (const std::string& t : look.tried) tried += (tried.empty() ? "" : ", ") + t;
        const bool package = m.filename.rfind("package://", 0) == 0;
        throw InputError(urdf_path + ": " + where + ": mesh file '" + m.filename + "' not found (looked in " + tried +
                         (package ? "; add the folder holding the package to $PHDLAB_PACKAGE_PATH or robot.package_path)"
                                  : ")"));
      }
      out.mesh_path = look.path;
      try {
        check_regular_file(out.mesh_path, kMaxMeshFileBytes, "mesh file");
      } catch (const InputError& e) {
        throw InputError(urdf_path + ": " + where + ": " + e.what());
      }
      if (is_lfs_pointer(out.mesh_path)) {
        throw InputError(urdf_path + ": " + where + ": " + out.mesh_path +
                         " is a Git LFS pointer, not the mesh: fetch the LFS object (git lfs pull)");
      }
      if (options.load_meshes || options.validate_meshes) {
        try {
          if (options.load_meshes) {
            out.mesh = load_mesh(out.mesh_path);
          } else {
            validate_mesh_once(out.mesh_path);
          }
        } catch (const InputError& e) {
          throw InputError(urdf_path + ": " + where + ": " + e.what());
        }
      }
      break;
    }
  }
  return out;
}

// The mass must be a finite number >= 0 and the tensor finite, always (even a placeholder's).
void check_mass(const Inertial& in, const std::string& urdf_path, const std::string& link) {
  const std::string where = urdf_path + ": link '" + link + "' <inertial>: ";
  if (!std::isfinite(in.mass_kg) || in.mass_kg < 0.0) {
    throw InputError(where + "<mass value> must be a finite number >= 0, got " + std::to_string(in.mass_kg));
  }
  if (!in.inertia_kgm2.allFinite()) throw InputError(where + "<inertia> has a non-finite entry");
}

// Why the tensor is not a real body's, empty when it is one.
std::string inertia_problem(const Eigen::Matrix3d& inertia_kgm2) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia_kgm2);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  const double scale = std::max(1e-12, ev.cwiseAbs().maxCoeff());
  char principal[120];
  std::snprintf(principal, sizeof principal, " (principal moments %.6g, %.6g, %.6g kg m^2)", ev(0), ev(1), ev(2));
  if (ev.minCoeff() < -1e-9 * scale) return std::string("is not positive semi-definite") + principal;
  // Principal moments of a real body obey the triangle inequality.
  if (ev(0) + ev(1) < ev(2) * (1.0 - 1e-6)) return std::string("violates the triangle inequality of principal moments") + principal;
  return {};
}

std::string inertia_values(const Eigen::Matrix3d& i) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "ixx=%g iyy=%g izz=%g ixy=%g ixz=%g iyz=%g", i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2),
                i(1, 2));
  return buf;
}

// Records a warning in the model and prints it on stderr once per process (models are loaded per case).
void warn(RobotModel& model, const std::string& text) {
  model.warnings.push_back(text);
  static std::mutex mutex;
  static std::set<std::string> shown;
  const std::lock_guard<std::mutex> lock(mutex);
  if (shown.insert(text).second) std::fprintf(stderr, "phdlab: warning: %s\n", text.c_str());
}

// A simulated link's tensor must be physical; a never-simulated link's (placeholder) is not looked at.
void check_inertia(RobotModel& model, Inertial& in, bool simulated, const UrdfLoadOptions& options,
                   const std::string& urdf_path, const std::string& link) {
  if (!simulated) return;
  const std::string problem = inertia_problem(in.inertia_kgm2);
  if (problem.empty()) return;
  const std::string where = urdf_path + ": link '" + link + "' <inertial>: <inertia> " + inertia_values(in.inertia_kgm2);
  if (!options.repair_inertia) {
    throw InputError(where + " " + problem + (options.repair_key.empty()
                                                  ? std::string("; give the link a physical tensor")
                                                  : "; set " + options.repair_key + " = true to use the nearest physical tensor"));
  }
  in.inertia_kgm2 = nearest_physical_inertia(in.inertia_kgm2);
  warn(model, where + " " + problem + ": replaced by the nearest physical tensor " + inertia_values(in.inertia_kgm2));
}

// urdfdom's XML parser (TinyXML 2.6) takes a UTF-8 lead byte's word for the length of its character and
// reads past the end of the text when the sequence is cut short (found by urdf_loader_fuzz: a file ending
// in byte 0xE0); a NUL byte would end the file early without a word. So a URDF must be UTF-8 text.
void check_utf8_text(const std::string& text, const std::string& path) {
  int line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const int more = c < 0x80 ? 0 : (c >= 0xC2 && c <= 0xDF) ? 1 : (c >= 0xE0 && c <= 0xEF) ? 2 : (c >= 0xF0 && c <= 0xF4) ? 3 : -1;
    bool ok = c != 0 && more >= 0 && i + more < text.size();
    for (int k = 1; ok && k <= more; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (!ok) {
      throw InputError(path + ":" + std::to_string(line) + ": malformed URDF: byte " + std::to_string(i + 1) +
                       (c == 0 ? " is a NUL" : " is not UTF-8 text") + " (a URDF is UTF-8 XML)");
    }
    if (c == '\n') ++line;
    i += more + 1;
  }
}

// STL files often carry all-zero facet normals, which assimp keeps (it generates normals only when there
// are none): a vertex whose normal is zero or not finite gets the area-weighted normal of its triangles.
void compute_missing_normals(MeshData::Part& part) {
  std::vector<bool> missing(part.normals.size());
  bool any = false;
  for (size_t v = 0; v < part.normals.size(); ++v) {
    const float n = part.normals[v].norm();
    missing[v] = !(std::isfinite(n) && n > 1e-6f);
    any = any || missing[v];
    if (!missing[v]) part.normals[v] /= n;
  }
  if (!any) return;
  std::vector<Eigen::Vector3f> sum(part.normals.size(), Eigen::Vector3f::Zero());
  for (size_t t = 0; t + 2 < part.indices.size(); t += 3) {
    const unsigned a = part.indices[t], b = part.indices[t + 1], c = part.indices[t + 2];
    const Eigen::Vector3f area_normal = (part.positions[b] - part.positions[a]).cross(part.positions[c] - part.positions[a]);
    for (unsigned v : {a, b, c}) sum[v] += area_normal;
  }
  for (size_t v = 0; v < part.normals.size(); ++v) {
    if (!missing[v]) continue;
    const float n = sum[v].norm();
    part.normals[v] = n > 0.0f ? Eigen::Vector3f(sum[v] / n) : Eigen::Vector3f::UnitZ();
  }
}

// urdfdom refuses a <visual> whose <material name> is defined nowhere; published models have such names
// (a material of a xacro not expanded). Drop those elements, each with a warning: the visual is drawn in
// the default grey. Returns the text urdfdom is to read (unchanged when no material is undefined).
std::string drop_undefined_materials(const std::string& text, const std::string& path, std::vector<std::string>& warnings) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) return text;  // urdfdom says why
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return text;
  std::set<std::string> defined;
  for (auto* m = robot->FirstChildElement("material"); m; m = m->NextSiblingElement("material")) {
    if (const char* n = m->Attribute("name")) defined.insert(n);
  }
  bool dropped = false;
  for (auto* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
    int index = 0;
    for (auto* visual = link->FirstChildElement("visual"); visual; visual = visual->NextSiblingElement("visual"), ++index) {
      tinyxml2::XMLElement* m = visual->FirstChildElement("material");
      const char* name = m ? m->Attribute("name") : nullptr;
      if (name == nullptr || defined.count(name) || m->FirstChildElement("color") || m->FirstChildElement("texture")) continue;
      warnings.push_back(path + ":" + std::to_string(m->GetLineNum()) + ": link '" + (link->Attribute("name") ? link->Attribute("name") : "") +
                         "' <visual> " + std::to_string(index) + ": material '" + name +
                         "' is defined nowhere in the file: drawn in the default grey");
      visual->DeleteChild(m);
      dropped = true;
    }
  }
  if (!dropped) return text;
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace

Eigen::Matrix3d nearest_physical_inertia(const Eigen::Matrix3d& inertia_kgm2) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (inertia_kgm2 + inertia_kgm2.transpose()));
  Eigen::Vector3d ev = eig.eigenvalues().cwiseMax(0.0);  // ascending
  // Euclidean projection onto {ev(2) <= ev(0) + ev(1)}: along (1, 1, -1) onto the plane of equality, moved
  // inside it by a relative 1e-7 so that checkers that recompute the moments in floating point (MuJoCo's
  // "A + B >= C") accept the result too.
  const double margin = 1e-7 * ev.sum();
  const double excess = ev(2) - ev(0) - ev(1);
  if (excess > 0.0) ev += Eigen::Vector3d(1.0, 1.0, -1.0) * ((excess + margin) / 3.0);
  return eig.eigenvectors() * ev.asDiagonal() * eig.eigenvectors().transpose();
}

std::shared_ptr<const MeshData> load_mesh(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": mesh file not found");
  check_regular_file(path, kMaxMeshFileBytes, "mesh file");
  if (is_lfs_pointer(path)) throw InputError(path + ": a Git LFS pointer, not the mesh: fetch the LFS object (git lfs pull)");
  // One importer per thread, reused: constructing one registers every format and step assimp has (a few
  // milliseconds), more than reading a small mesh. Its scene is freed on the way out, error or not.
  thread_local Assimp::Importer importer;
  struct FreeScene {
    Assimp::Importer& importer;
    ~FreeScene() { importer.FreeScene(); }
  } free_scene{importer};
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
                aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mNumMeshes == 0) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "no triangle mesh in the file";
    throw InputError(path + ": cannot read mesh: " + why);
  }
  // assimp turns every Collada scene Y-up (a Z-up file comes out rotated -90 deg about x); URDF meshes
  // are drawn in a z-up world, as rviz, Gazebo and DART draw them: turn assimp's +y back to +z. Its
  // <unit meter> scale is kept (metres, as rviz and Gazebo read it).
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const bool collada = ext == ".dae" || ext == ".zae";
  const Eigen::Matrix3f z_from_assimp = collada ? Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitX()).toRotationMatrix()
                                                : Eigen::Matrix3f::Identity();
  auto mesh = std::make_shared<MeshData>();
  mesh->path = path;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    MeshData::Part part;
    part.positions.reserve(am->mNumVertices);
    part.normals.reserve(am->mNumVertices);
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      part.positions.emplace_back(z_from_assimp * Eigen::Vector3f(p.x, p.y, p.z));
      mesh->bounds.extend(part.positions.back());
      const aiVector3D n = am->HasNormals() ? am->mNormals[v] : aiVector3D(0, 0, 0);
      part.normals.emplace_back(z_from_assimp * Eigen::Vector3f(n.x, n.y, n.z));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) part.indices.push_back(face.mIndices[k]);
    }
    compute_missing_normals(part);
    if (am->mMaterialIndex < scene->mNumMaterials) {
      aiColor4D c;
      if (scene->mMaterials[am->mMaterialIndex]->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) {
        part.diffuse_rgba = Eigen::Vector4f(c.r, c.g, c.b, c.a);
        part.has_material_color = true;
      }
    }
    if (!part.indices.empty()) mesh->parts.push_back(std::move(part));
  }
  if (mesh->parts.empty()) throw InputError(path + ": cannot read mesh: no triangles in the file");
  return mesh;
}

int RobotModel::link_index(const std::string& n) const {
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

int RobotModel::joint_index(const std::string& n) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

namespace {
template <class Items>
std::string names_of(const Items& items) {
  std::string s;
  for (const auto& it : items) s += (s.empty() ? "" : ", ") + it.name;
  return s;
}
}  // namespace

int RobotModel::require_link(const std::string& n, const std::string& what) const {
  const int i = link_index(n);
  if (i < 0) throw InputError(what + ": robot '" + name + "' has no link '" + n + "'; it has: " + names_of(links));
  return i;
}

int RobotModel::require_joint(const std::string& n, const std::string& what) const {
  const int i = joint_index(n);
  if (i < 0) throw InputError(what + ": robot '" + name + "' has no joint '" + n + "'; it has: " + names_of(joints));
  return i;
}

double RobotModel::total_mass_kg() const {
  double m = 0.0;
  for (const Link& l : links) m += l.inertial.mass_kg;
  return m;
}

RobotModel load_urdf(const std::string& path, const UrdfLoadOptions& options) {
  const std::string text = read_regular_file(path, kMaxUrdfFileBytes, "URDF file");
  check_utf8_text(text, path);  // before any XML parser reads it (TinyXML trusts UTF-8 lead bytes)
  check_urdf_xml(text, path);   // urdfdom silently drops some malformed elements: check them first

  std::vector<std::string> material_warnings;
  const std::string urdf_text = drop_undefined_materials(text, path, material_warnings);
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(urdf_text);
  console_bridge::restorePreviousOutputHandler();
  // An error urdfdom logs is a refusal even when it still returned a model (it then dropped something).
  if (!urdf_model || !handler.first_error.empty()) {
    throw InputError(path + ": malformed URDF: " + (handler.first_error.empty() ? "parse failed" : handler.first_error));
  }
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) throw InputError(path + ": malformed URDF: no root link");
  // urdfdom links a parent to its children by shared_ptr, so a joint loop (found by urdf_loader_fuzz) is a
  // reference cycle: unlink every link when done, or the parsed model outlives this call.
  struct UnlinkOnExit {
    urdf::ModelInterface& m;
    ~UnlinkOnExit() {
      for (auto& [name, link] : m.links_) link->child_links.clear();
    }
  } unlink_on_exit{*urdf_model};
  // urdfdom accepts what is not a tree: a link that is the child of two joints (visited twice below, or
  // without end when the joints form a loop through the root's subtree) and links on a loop of their own
  // (never reached from the root, silently dropped).
  {
    std::map<std::string, std::string> parent_joint_of;
    for (const auto& [name, joint] : urdf_model->joints_) {
      const auto [it, first] = parent_joint_of.emplace(joint->child_link_name, name);
      if (!first) {
        throw InputError(path + ": link '" + joint->child_link_name + "' is the child of two joints ('" + it->second +
                         "' and '" + name + "'); a URDF must be a tree");
      }
    }
  }

  RobotModel model;
  for (const std::string& w : material_warnings) warn(model, w);
  model.name = urdf_model->getName();
  model.source_path = path;
  for (const auto& [link_name, mass] : options.link_mass_kg) {
    if (!urdf_model->getLink(link_name)) {
      throw InputError(path + ": mass override names link '" + link_name + "', which the URDF does not have");
    }
    if (!std::isfinite(mass) || mass < 0.0) {
      throw InputError(path + ": mass override for link '" + link_name + "' must be >= 0 kg, got " + std::to_string(mass));
    }
  }

  // Depth-first from the root; joints[j] is the parent joint of links[j + 1].
  // welded: the link is the fixed-base root or welded to it by fixed joints, so never simulated.
  std::function<void(const urdf::LinkConstSharedPtr&, int, bool)> visit = [&](const urdf::LinkConstSharedPtr& ul,
                                                                               int parent_joint, bool welded) {
    const int link_id = static_cast<int>(model.links.size());
    model.links.emplace_back();
    {
      Link& link = model.links.back();
      link.name = ul->name;
      link.parent_joint = parent_joint;
      if (ul->inertial) {
        const auto& in = *ul->inertial;
        link.inertial.mass_kg = in.mass;
        link.inertial.link_from_com = to_iso(in.origin);
        link.inertial.inertia_kgm2 << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      }
      check_mass(link.inertial, path, link.name);
      check_inertia(model, link.inertial, !welded, options, path, link.name);
      if (auto it = options.link_mass_kg.find(link.name); it != options.link_mass_kg.end()) {
        const double old_mass = link.inertial.mass_kg;
        if (old_mass > 0.0) link.inertial.inertia_kgm2 *= it->second / old_mass;
        link.inertial.mass_kg = it->second;
      }
      for (size_t v = 0; v < ul->visual_array.size(); ++v) {
        const auto& uv = ul->visual_array[v];
        VisualShape vis;
        vis.geometry = convert_geometry(uv->geometry, path, "link '" + link.name + "' <visual> " + std::to_string(v),
                                        options);
        vis.link_from_shape = to_iso(uv->origin);
        vis.material_name = uv->material_name;
        if (uv->material) {
          const auto& c = uv->material->color;
          vis.rgba = Eigen::Vector4d(c.r, c.g, c.b, c.a);
          vis.has_color = true;
        }
        link.visuals.push_back(std::move(vis));
      }
      for (size_t c = 0; c < ul->collision_array.size(); ++c) {
        const auto& uc = ul->collision_array[c];
        CollisionShape col;
        col.geometry = convert_geometry(uc->geometry, path, "link '" + link.name + "' <collision> " + std::to_string(c),
                                        options);
        col.link_from_shape = to_iso(uc->origin);
        link.collisions.push_back(std::move(col));
      }
    }
    for (const auto& uj : ul->child_joints) {
      const int joint_id = static_cast<int>(model.joints.size());
      model.joints.emplace_back();
      model.links[link_id].child_joints.push_back(joint_id);
      {
        Joint& j = model.joints.back();
        j.name = uj->name;
        j.parent_link = link_id;
        j.parent_from_joint = to_iso(uj->parent_to_joint_origin_transform);
        const std::string where = path + ": joint '" + j.name + "': ";
        switch (uj->type) {
          case urdf::Joint::REVOLUTE: j.type = JointType::Revolute; break;
          case urdf::Joint::CONTINUOUS: j.type = JointType::Continuous; break;
          case urdf::Joint::PRISMATIC: j.type = JointType::Prismatic; break;
          case urdf::Joint::FIXED: j.type = JointType::Fixed; break;
          default:
            throw InputError(where + "unsupported joint type (expected revolute, continuous, prismatic or fixed)");
        }
        if (j.moves()) {
          const Eigen::Vector3d axis(uj->axis.x, uj->axis.y, uj->axis.z);
          if (!(axis.norm() > 1e-9)) throw InputError(where + "<axis> must be non-zero");
          j.axis = axis.normalized();
          j.dof_index = model.num_dofs++;
          model.dof_joints.push_back(joint_id);
        }
        if (uj->limits) {
          j.effort_limit = uj->limits->effort;
          j.velocity_limit = uj->limits->velocity;
          if (j.type == JointType::Revolute || j.type == JointType::Prismatic) {
            j.lower = uj->limits->lower;
            j.upper = uj->limits->upper;
            j.has_position_limits = j.lower < j.upper;
            if (j.lower > j.upper) throw InputError(where + "<limit> lower must not exceed upper");
          }
          if (j.effort_limit < 0.0 || j.velocity_limit < 0.0) {
            throw InputError(where + "<limit> effort and velocity must be >= 0");
          }
        }
        if (uj->mimic) {
          j.mimic_joint = uj->mimic->joint_name;
          j.mimic_multiplier = uj->mimic->multiplier;
          j.mimic_offset = uj->mimic->offset;
          if (!std::isfinite(j.mimic_multiplier) || !std::isfinite(j.mimic_offset)) {
            throw InputError(where + "<mimic> multiplier and offset must be finite");
          }
          if (j.mimic_multiplier == 0.0) {
            throw InputError(where + "<mimic multiplier=\"0\">: expected a non-zero multiplier (0 holds the joint at the "
                             "offset whatever joint '" + j.mimic_joint + "' does: make it a fixed joint)");
          }
        }
        if (uj->dynamics) {
          j.damping = uj->dynamics->damping;
          j.friction = uj->dynamics->friction;
          if (j.damping < 0.0 || j.friction < 0.0) throw InputError(where + "<dynamics> damping and friction must be >= 0");
        }
      }
      const auto child = urdf_model->getLink(uj->child_link_name);
      if (!child) throw InputError(path + ": joint '" + uj->name + "': child link '" + uj->child_link_name + "' not found");
      model.joints[joint_id].child_link = static_cast<int>(model.links.size());
      visit(child, joint_id, welded && uj->type == urdf::Joint::FIXED);
    }
  };
  visit(root, -1, options.fixed_base);
  for (const auto& [name, link] : urdf_model->links_) {
    if (model.link_index(name) < 0) {
      throw InputError(path + ": link '" + name + "' is not connected to the root link '" + root->name +
                       "' (its joints form a loop)");
    }
  }

  for (size_t j = 0; j < model.joints.size(); ++j) {
    const Link& child = model.links[model.joints[j].child_link];
    if (model.joints[j].moves() && child.inertial.mass_kg <= 0.0) {
      // A massless moving link gives a singular mass matrix; say so rather than let the engine blow up.
      bool has_massive_descendant = false;
      std::function<void(int)> scan = [&](int l) {
        if (model.links[l].inertial.mass_kg > 0.0) has_massive_descendant = true;
        for (int cj : model.links[l].child_joints) scan(model.joints[cj].child_link);
      };
      scan(model.joints[j].child_link);
      if (!has_massive_descendant) {
        throw InputError(path + ": link '" + child.name + "' moves on joint '" + model.joints[j].name +
                         "' but has no mass: give it an <inertial>");
      }
    }
  }
  for (const Joint& j : model.joints) {
    if (j.mimic_joint.empty()) continue;
    const int master = model.joint_index(j.mimic_joint);
    if (master < 0 || !model.joints[master].moves() || !j.moves() || j.mimic_joint == j.name) {
      throw InputError(path + ": joint '" + j.name + "': <mimic joint=\"" + j.mimic_joint +
                       "\"> must name another moving joint of the URDF, and the mimic joint must move");
    }
  }
  // A chain of mimics (c follows b, which follows a) is composed to its first master, as MoveIt does:
  // q_c = m_c (m_b q_a + o_b) + o_c. A chain that comes back to a joint of it is a loop.
  const std::vector<Joint> as_given = model.joints;
  for (Joint& j : model.joints) {
    if (j.mimic_joint.empty()) continue;
    std::string chain = j.name;
    std::set<std::string> seen{j.name};
    for (;;) {
      const Joint& master = as_given[model.joint_index(j.mimic_joint)];
      chain += " -> " + master.name;
      if (!seen.insert(master.name).second) {
        throw InputError(path + ": joint '" + j.name + "': its <mimic> chain never reaches a joint that no <mimic> drives (" +
                         chain + ": a loop)");
      }
      if (master.mimic_joint.empty()) break;
      j.mimic_offset += j.mimic_multiplier * master.mimic_offset;
      j.mimic_multiplier *= master.mimic_multiplier;
      j.mimic_joint = master.mimic_joint;
    }
  }
  // Depth-first order makes joint j the parent of link j + 1: check the invariant stated in the header.
  for (size_t j = 0; j < model.joints.size(); ++j) {
    if (model.joints[j].child_link != static_cast<int>(j) + 1) throw std::logic_error("robot model ordering invariant");
  }
  return model;
}

}  // namespace phd::physics
