#include "hinfcon/robot/builtin_robots.h"

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

LinkInertia body(double mass, const Vec3& com, double ixx, double iyy, double izz) {
  LinkInertia l;
  l.mass = mass;
  l.com = com;
  l.inertia = Vec3(ixx, iyy, izz).asDiagonal();
  return l;
}

// Three links of the planar2 reference arm (lib/scenarios/planar2-wall.toml: l = 1 m, lc = 0.5 m,
// m = 1 kg, I = 1/12 kg m² about the centre of mass, normal to the plane) in a horizontal plane:
// standard DH with a_i = 1 m, α_i = d_i = 0, so frame i sits at the far end of link i and the
// centre of mass is at (lc − l, 0, 0) = (−0.5, 0, 0) m. Gravity (0, 0, −9.81) m/s² is normal to the
// plane, so G ≡ 0. The out-of-plane moments do not enter the planar dynamics; they are chosen here
// to make each link a physically valid thin bar along x: I_xx = 1e-4 kg m², I_yy = I_zz = 1/12.
DhTable planar3() {
  DhTable t;
  t.name = "planar3";
  t.convention = DhConvention::kStandard;
  for (int i = 0; i < 3; ++i) {
    DhRow r;
    r.a = 1.0;
    r.link = body(1.0, Vec3(-0.5, 0.0, 0.0), 1e-4, 1.0 / 12.0, 1.0 / 12.0);
    t.rows.push_back(r);
  }
  t.gravity = Vec3(0.0, 0.0, -9.81);
  t.tool = Vec3::Zero();  // the far end of link 3
  return t;
}

// Unimation PUMA 560 (six revolute joints), modified DH. Every number below except the two marked
// "placeholder" is from B. Armstrong, O. Khatib and J. Burdick, "The explicit dynamic model and
// inertial parameters of the PUMA 560 arm", Proc. IEEE ICRA 1986, pp. 510–518, as transcribed in
// P. Corke's Robotics Toolbox for MATLAB, models/mdl_puma560akb.m (DH rows [θ d a α], link masses
// m, centres of mass r in the link frame, inertia [Ixx Iyy Izz Ixy Iyz Ixz] about the centre of
// mass; all products of inertia are zero there). Motor armature inertias and gear ratios of that
// file are actuator data, not rigid-body parameters of (8), and are left out.
// Link 1: AKB report only its moment about joint axis 1 (Izz1 = 0.35 kg m²) and mass 0. Link 1
// turns about the fixed axis z1 through its centre of mass, so its mass and its moments about x1
// and y1 do not enter M, C or G; they are set to the placeholders m1 = 1 kg and
// Ixx1 = Iyy1 = 0.35 kg m² only to make the body physically valid.
// Gravity (0, 0, −9.81) m/s² along −z0 (z0 = joint axis 1, vertical, pointing up), as in the same
// toolbox. The end-effector point is the origin of frame 6 (the wrist centre).
DhTable puma560() {
  DhTable t;
  t.name = "puma560";
  t.convention = DhConvention::kModified;
  //            a        alpha        d
  const double dh[6][3] = {{0.0, 0.0, 0.0},        {0.0, -kPi / 2, 0.2435},
                           {0.4318, 0.0, -0.0934}, {-0.0203, kPi / 2, 0.4331},
                           {0.0, -kPi / 2, 0.0},   {0.0, kPi / 2, 0.0}};
  const LinkInertia links[6] = {body(1.0 /* placeholder */, Vec3(0.0, 0.0, 0.0),
                                     0.35 /* placeholder */, 0.35 /* placeholder */, 0.35),
                                body(17.4, Vec3(0.068, 0.006, -0.016), 0.13, 0.524, 0.539),
                                body(4.8, Vec3(0.0, -0.070, 0.014), 0.066, 0.0125, 0.066),
                                body(0.82, Vec3(0.0, 0.0, -0.019), 1.8e-3, 1.8e-3, 1.3e-3),
                                body(0.34, Vec3(0.0, 0.0, 0.0), 0.3e-3, 0.3e-3, 0.4e-3),
                                body(0.09, Vec3(0.0, 0.0, 0.032), 0.15e-3, 0.15e-3, 0.04e-3)};
  for (int i = 0; i < 6; ++i) {
    DhRow r;
    r.a = dh[i][0];
    r.alpha = dh[i][1];
    r.d = dh[i][2];
    r.link = links[i];
    t.rows.push_back(r);
  }
  t.gravity = Vec3(0.0, 0.0, -9.81);
  t.tool = Vec3::Zero();
  return t;
}

}  // namespace

std::vector<std::string> builtin_robot_names() { return {"planar3", "puma560"}; }

DhTable builtin_robot_table(const std::string& name) {
  if (name == "planar3") return planar3();
  if (name == "puma560") return puma560();
  std::string known;
  for (const std::string& n : builtin_robot_names()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError("robot: unknown built-in robot '" + name + "' (known: " + known + ")");
}

std::shared_ptr<SerialChain> make_builtin_robot(const std::string& name) {
  return make_serial_chain(builtin_robot_table(name));
}

}  // namespace hinfcon
