#include "reach/sim/robot_model.h"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "reach/common/file_checks.h"

namespace reach::sim {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  return t;
}

Shape toShape(const std::string& source, const std::string& link, const urdf::Geometry& g,
              const urdf::Pose& origin) {
  Shape s;
  s.origin = toIsometry(origin);
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      s.type = Shape::Type::kBox;
      s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      s.type = Shape::Type::kCylinder;
      s.size = Eigen::Vector3d(c.radius, c.length, 0.0);
      break;
    }
    case urdf::Geometry::SPHERE: {
      s.type = Shape::Type::kSphere;
      s.size = Eigen::Vector3d(static_cast<const urdf::Sphere&>(g).radius, 0.0, 0.0);
      break;
    }
    default:
      fail(source,
           "link '" + link + "': mesh geometry is not supported (use box, cylinder, sphere)");
  }
  if (!(s.size.array() >= 0.0).all() || !s.size.allFinite())
    fail(source, "link '" + link + "': negative or non-finite geometry size");
  return s;
}

// Mass properties of one URDF link in its own frame: COM and inertia about the COM.
struct MassProps {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com, in the link frame
};

// Joint limits beyond this many radians are no limits, and their span would overflow the
// action space's scaling once both ends grow towards DBL_MAX.
constexpr double kMaxJointLimit = 1e4;

MassProps massOf(const std::string& source, const urdf::Link& link) {
  MassProps m;
  if (!link.inertial) return m;
  const auto& in = *link.inertial;
  // urdfdom refuses NaN and overflow but takes any finite number: a negative mass or moment
  // would be merged into its neighbours' and make Bullet's bodies accelerate the wrong way.
  if (!(in.mass >= 0.0) || !(in.ixx >= 0.0 && in.iyy >= 0.0 && in.izz >= 0.0)) {
    fail(source, "link '" + link.name + "': negative mass or principal moment of inertia");
  }
  const Eigen::Isometry3d frame = toIsometry(in.origin);
  Eigen::Matrix3d i;
  i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  m.mass = in.mass;
  m.com = frame.translation();
  m.inertia = frame.linear() * i * frame.linear().transpose();
  return m;
}

// Sum of two bodies' mass properties (parallel-axis theorem about the joint COM).
MassProps combine(const MassProps& a, const MassProps& b) {
  MassProps out;
  out.mass = a.mass + b.mass;
  if (out.mass <= 0.0) return out;
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  auto shifted = [&](const MassProps& p) {
    const Eigen::Vector3d d = p.com - out.com;
    return Eigen::Matrix3d(
        p.inertia + p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  out.inertia = shifted(a) + shifted(b);
  return out;
}

MassProps transformed(const MassProps& m, const Eigen::Isometry3d& parent_from_child) {
  MassProps out = m;
  out.com = parent_from_child * m.com;
  out.inertia = parent_from_child.linear() * m.inertia * parent_from_child.linear().transpose();
  return out;
}

struct Builder {
  std::string source;
  std::string tool_frame;
  const urdf::ModelInterface* urdf = nullptr;
  RobotModel model;
  MassProps current_mass;
  bool tool_found = false;

  void addShapes(LinkDesc& desc, const urdf::Link& link, const Eigen::Isometry3d& owner_from_link) {
    for (const auto& c : link.collision_array) {
      if (!c || !c->geometry) continue;
      Shape s = toShape(source, link.name, *c->geometry, c->origin);
      s.origin = owner_from_link * s.origin;
      desc.collisions.push_back(s);
    }
    for (const auto& v : link.visual_array) {
      if (!v || !v->geometry) continue;
      Shape s = toShape(source, link.name, *v->geometry, v->origin);
      s.origin = owner_from_link * s.origin;
      if (v->material)
        s.rgba = Eigen::Vector4f(v->material->color.r, v->material->color.g, v->material->color.b,
                                 v->material->color.a);
      desc.visuals.push_back(s);
    }
  }

  // Merges `link` (and, recursively, its fixed children) into the current last link of the
  // model; returns the one movable joint leaving the merged group (nullptr at the chain end).
  urdf::JointConstSharedPtr absorb(const urdf::Link& link, const Eigen::Isometry3d& owner_from_link,
                                   urdf::JointConstSharedPtr moving) {
    LinkDesc& desc = model.links.back();
    addShapes(desc, link, owner_from_link);
    current_mass = combine(current_mass, transformed(massOf(source, link), owner_from_link));
    if (link.name == tool_frame) {
      if (model.links.size() == 1)
        fail(source, "tool frame '" + tool_frame + "' is on the fixed base");
      model.tool_offset = owner_from_link;
      tool_found = true;
    }
    for (const auto& j : link.child_joints) {
      const auto child = urdf->getLink(j->child_link_name);
      if (!child) fail(source, "joint '" + j->name + "' has no child link");
      const Eigen::Isometry3d owner_from_child =
          owner_from_link * toIsometry(j->parent_to_joint_origin_transform);
      switch (j->type) {
        case urdf::Joint::FIXED:
          moving = absorb(*child, owner_from_child, moving);
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
          if (moving)
            fail(source, "not a serial chain: joints '" + moving->name + "' and '" + j->name +
                             "' both move children of link '" + desc.name + "'");
          moving = j;
          moving_origin = owner_from_child;
          break;
        default:
          fail(source, "joint '" + j->name +
                           "' has an unsupported type (only revolute, continuous and fixed)");
      }
    }
    return moving;
  }

  Eigen::Isometry3d moving_origin = Eigen::Isometry3d::Identity();

  void finishLink() {
    LinkDesc& desc = model.links.back();
    desc.mass = current_mass.mass;
    desc.inertial_origin = Eigen::Isometry3d::Identity();
    desc.inertial_origin.translation() = current_mass.com;
    desc.inertia = current_mass.inertia;
    current_mass = MassProps{};
  }

  JointDesc jointDesc(const urdf::Joint& j) const {
    JointDesc d;
    d.name = j.name;
    d.origin = moving_origin;
    d.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
    if (!(d.axis.norm() > 1e-9)) fail(source, "joint '" + j.name + "' has a zero axis");
    d.axis.normalize();
    // An axis of huge components has an infinite norm and normalises to zero.
    if (!(std::abs(d.axis.norm() - 1.0) < 1e-9))
      fail(source, "joint '" + j.name + "' has an axis too long to normalise");
    if (j.type == urdf::Joint::CONTINUOUS || !j.limits) {
      d.lower = -std::numbers::pi;
      d.upper = std::numbers::pi;
    } else {
      d.lower = j.limits->lower;
      d.upper = j.limits->upper;
    }
    if (j.limits) {
      d.effort = j.limits->effort;
      d.velocity = j.limits->velocity;
    }
    if (j.dynamics) {
      d.damping = j.dynamics->damping;
      d.friction = j.dynamics->friction;
    }
    if (!(d.lower < d.upper)) fail(source, "joint '" + j.name + "': lower limit not below upper");
    if (!(std::abs(d.lower) <= kMaxJointLimit && std::abs(d.upper) <= kMaxJointLimit)) {
      fail(source, "joint '" + j.name + "': limits beyond +-1e4 rad");
    }
    if (!(d.damping >= 0.0 && d.friction >= 0.0))
      fail(source, "joint '" + j.name + "': negative damping or friction");
    if (!(d.effort > 0.0)) fail(source, "joint '" + j.name + "': effort limit must be positive");
    if (!(d.velocity > 0.0))
      fail(source, "joint '" + j.name + "': velocity limit must be positive");
    return d;
  }

  void build() {
    auto root = urdf->getRoot();
    if (!root) fail(source, "URDF has no root link");
    model.name = urdf->getName();
    model.tool_frame = tool_frame;
    model.links.emplace_back().name = root->name;
    auto moving = absorb(*root, Eigen::Isometry3d::Identity(), nullptr);
    while (moving) {
      finishLink();
      const JointDesc joint = jointDesc(*moving);
      const auto child = urdf->getLink(moving->child_link_name);
      model.joints.push_back(joint);
      model.links.emplace_back().name = child->name;
      moving = absorb(*child, Eigen::Isometry3d::Identity(), nullptr);
      if (tool_found && moving)
        fail(source, "tool frame '" + tool_frame + "' is not fixed to the last moving link");
    }
    finishLink();
    for (std::size_t i = 1; i < model.links.size(); ++i)
      if (!(model.links[i].mass > 0.0))
        fail(source, "moving link '" + model.links[i].name + "' has no mass (add an <inertial>)");
    if (model.joints.empty()) fail(source, "the robot has no revolute or continuous joint");
    if (!tool_found)
      fail(source, "tool frame '" + tool_frame +
                       "' not found (it must be a link fixed to the last moving link)");
    checkFinite();
  }

  // Each value was finite as read, but merging links and composing origins multiplies and
  // adds them: 1e308 twice is infinity, which Bullet turns into NaN poses.
  void checkFinite() const {
    const auto finite = [](const Eigen::Isometry3d& t) { return t.matrix().allFinite(); };
    for (const LinkDesc& l : model.links) {
      bool ok = std::isfinite(l.mass) && l.inertia.allFinite() && finite(l.inertial_origin);
      for (const auto* shapes : {&l.collisions, &l.visuals})
        for (const Shape& sh : *shapes) ok = ok && finite(sh.origin);
      if (!ok) fail(source, "link '" + l.name + "': a mass, inertia or origin overflows");
    }
    for (const JointDesc& j : model.joints) {
      if (!finite(j.origin) || !j.axis.allFinite() || !std::isfinite(j.effort) ||
          !std::isfinite(j.velocity) || !std::isfinite(j.damping) || !std::isfinite(j.friction))
        fail(source, "joint '" + j.name + "': an origin, axis or limit overflows");
    }
    if (!finite(model.tool_offset)) fail(source, "the tool frame's offset overflows");
  }
};

// A URDF is a tree. urdfdom builds its links' parent and child pointers before it checks
// that, and a joint that closes a loop leaves a ring of shared pointers it never frees (found
// by fuzz/urdf_fuzz.cc); so the joints are checked here first. Names only: urdfdom reports
// everything else.
void checkJointTree(const std::string& urdf_xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(urdf_xml.c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (!robot) return;                            // urdfdom's error says what is wrong
  std::map<std::string, std::string> parent_of;  // child link -> parent link
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* p = parent ? parent->Attribute("link") : nullptr;
    const char* c = child ? child->Attribute("link") : nullptr;
    if (!p || !c) continue;
    const char* name = j->Attribute("name");
    const std::string joint = name ? name : "?";
    if (!parent_of.emplace(c, p).second) {
      fail(source, "link '" + std::string(c) + "' is the child of two joints (joint '" + joint +
                       "' is the second); a URDF is a tree");
    }
  }
  // Walking up from any link must end at the root within as many steps as there are joints.
  for (const auto& [link, ignored] : parent_of) {
    std::string at = link;
    for (std::size_t steps = 0; parent_of.count(at); ++steps) {
      if (steps > parent_of.size()) {
        fail(source, "the joints form a loop through link '" + link + "'; a URDF is a tree");
      }
      at = parent_of.at(at);
    }
  }
}

std::shared_ptr<const RobotModel> parseRobotModelFrom(const std::string& urdf_xml,
                                                      const std::string& tool_frame,
                                                      const std::string& source) {
  checkJointTree(urdf_xml, source);
  const auto urdf = urdf::parseURDF(urdf_xml);
  if (!urdf) fail(source, "malformed URDF (urdfdom could not parse it)");
  Builder b;
  b.source = source;
  b.tool_frame = tool_frame;
  b.urdf = urdf.get();
  b.build();
  return std::make_shared<const RobotModel>(std::move(b.model));
}

}  // namespace

std::shared_ptr<const RobotModel> parseRobotModel(const std::string& urdf_xml,
                                                  const std::string& tool_frame) {
  return parseRobotModelFrom(urdf_xml, tool_frame, "<urdf string>");
}

std::shared_ptr<const RobotModel> loadRobotModel(const std::string& urdf_path,
                                                 const std::string& tool_frame) {
  // A FIFO or a device would be read without end; a robot description is tens of kB.
  constexpr std::uintmax_t kMaxUrdfBytes = 16 << 20;
  if (const auto problem = fileProblem(urdf_path, kMaxUrdfBytes)) fail(urdf_path, *problem);
  std::ifstream in(urdf_path);
  if (!in) fail(urdf_path, "cannot open the URDF file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseRobotModelFrom(ss.str(), tool_frame, urdf_path);
}

}  // namespace reach::sim
