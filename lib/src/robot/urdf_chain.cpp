#include "hinfcon/robot/urdf_chain.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

// Collects the parser's error messages (console_bridge) while it runs, so they reach the
// ConfigError instead of stderr.
class ParserMessages final : public console_bridge::OutputHandler {
 public:
  ParserMessages() { console_bridge::useOutputHandler(this); }
  ~ParserMessages() override { console_bridge::restorePreviousOutputHandler(); }
  ParserMessages(const ParserMessages&) = delete;
  ParserMessages& operator=(const ParserMessages&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    text_ += (text_.empty() ? "" : "; ") + text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  return Eigen::Translation3d(pose.position.x, pose.position.y, pose.position.z) *
         Eigen::Quaterniond(w, x, y, z).normalized();
}

// Mass, centre of mass and tensor about it in the link frame, from <inertial>.
LinkInertia to_link_inertia(const urdf::Inertial& in) {
  const Eigen::Isometry3d T = to_isometry(in.origin);
  Eigen::Matrix3d Ic;
  Ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  LinkInertia l;
  l.mass = in.mass;
  l.com = T.translation();
  l.inertia = T.linear() * Ic * T.linear().transpose();
  return l;
}

// Two bodies in one frame as one: the parameters about the frame origin add.
LinkInertia merged(const LinkInertia& a, const LinkInertia& b) {
  return link_inertia_from_parameters(inertial_parameters(a) + inertial_parameters(b));
}

bool is_massless(const urdf::Inertial& in) {
  return in.mass == 0.0 && in.ixx == 0.0 && in.ixy == 0.0 && in.ixz == 0.0 && in.iyy == 0.0 &&
         in.iyz == 0.0 && in.izz == 0.0;
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "of unknown type";
  }
}

// urdfdom reads a number it cannot parse ("nan", "1e999", "heavy") as 0 or a default without a
// word, so the numbers of <mass>, <inertia> and <origin> are checked in the text first, with the
// line they are on.
void check_numbers(const std::string& xml, const std::string& source) {
  static const std::regex element(R"re(<(mass|inertia|origin|axis)\b([^>]*)>)re");
  static const std::regex attribute(R"re(([A-Za-z_]+)\s*=\s*"([^"]*)")re");
  for (auto e = std::sregex_iterator(xml.begin(), xml.end(), element); e != std::sregex_iterator();
       ++e) {
    const std::string attrs = (*e)[2];
    for (auto a = std::sregex_iterator(attrs.begin(), attrs.end(), attribute);
         a != std::sregex_iterator(); ++a) {
      std::istringstream words((*a)[2].str());
      std::string word;
      while (words >> word) {
        char* end = nullptr;
        const double x = std::strtod(word.c_str(), &end);
        if (end == word.c_str() + word.size() && std::isfinite(x)) continue;
        const long line = 1 + std::count(xml.begin(), xml.begin() + e->position(), '\n');
        throw ConfigError("urdf " + source + ":" + std::to_string(line) + ": <" + (*e)[1].str() +
                          " " + (*a)[1].str() + ">: expected finite numbers, got '" +
                          (*a)[2].str() + "'");
      }
    }
  }
}

SerialChainDescription from_model(const urdf::ModelInterface& model, const std::string& source) {
  const std::string where = "urdf " + source;
  SerialChainDescription d;
  d.name = model.getName();
  // Pose of the current link frame in the last moving link frame (the root frame before the first
  // revolute joint).
  Eigen::Isometry3d carried = Eigen::Isometry3d::Identity();
  urdf::LinkConstSharedPtr link = model.getRoot();
  while (!link->child_joints.empty()) {
    if (link->child_joints.size() > 1) {
      std::string names;
      for (const auto& j : link->child_joints)
        names += (names.empty() ? "'" : ", '") + j->name + "'";
      throw ConfigError(where + ": link '" + link->name + "' has " +
                        std::to_string(link->child_joints.size()) + " child joints (" + names +
                        "); only a serial chain is supported");
    }
    const urdf::Joint& joint = *link->child_joints.front();
    const urdf::LinkConstSharedPtr child = model.getLink(joint.child_link_name);
    const std::string link_where = where + ": link '" + child->name + "'";
    const Eigen::Isometry3d origin = to_isometry(joint.parent_to_joint_origin_transform);
    if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
      if (!child->inertial)
        throw ConfigError(link_where + " (turned by joint '" + joint.name + "') has no <inertial>");
      RevoluteJoint r;
      r.name = joint.name;
      r.before = carried * origin;
      r.axis = Vec3(joint.axis.x, joint.axis.y, joint.axis.z);
      if (!(r.axis.norm() > 1e-12))
        throw ConfigError(where + ": joint '" + joint.name + "' has a zero <axis>");
      r.link_name = child->name;
      r.link = to_link_inertia(*child->inertial);
      check_link_inertia(r.link, link_where);  // its warnings: the chain's, on the merged body
      d.joints.push_back(r);
      carried = Eigen::Isometry3d::Identity();
    } else if (joint.type == urdf::Joint::FIXED) {
      carried = carried * origin;
      if (!d.joints.empty() && child->inertial && !is_massless(*child->inertial)) {
        LinkInertia l = to_link_inertia(*child->inertial);
        for (std::string& w : check_link_inertia(l, link_where + " (fixed to link '" +
                                                        d.joints.back().link_name + "')"))
          d.warnings.push_back(std::move(w));
        d.joints.back().link = merged(d.joints.back().link, transform_inertia(l, carried));
      }
    } else {
      throw ConfigError(where + ": joint '" + joint.name + "' is " + type_name(joint.type) +
                        "; only revolute, continuous and fixed joints are supported");
    }
    link = child;
  }
  if (d.joints.empty()) throw ConfigError(where + ": the chain has no revolute joint");
  d.tool = carried.translation();
  return d;
}

}  // namespace

SerialChainDescription load_urdf_string(const std::string& xml, const std::string& source) {
  check_numbers(xml, source);
  urdf::ModelInterfaceSharedPtr model;
  std::string reason;
  {
    ParserMessages messages;
    model = urdf::parseURDF(xml);
    reason = messages.text();
  }
  if (!model)
    throw ConfigError("urdf " + source + ": not a valid URDF document" +
                      (reason.empty() ? "" : " (" + reason + ")"));
  return from_model(*model, source);
}

SerialChainDescription load_urdf_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("urdf " + path + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return load_urdf_string(text.str(), path);
}

}  // namespace hinfcon
