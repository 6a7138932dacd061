#include "safety/franka_model.hpp"

#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "franka_panda_json.hpp"

namespace fg {
namespace {

using nlohmann::json;

Vector7d vec7(const json& j, const char* key) {
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != 7) {
    throw std::logic_error(std::string("embedded panda.json: ") + key + ": expected 7 numbers");
  }
  Vector7d v;
  for (int i = 0; i < 7; ++i) v[i] = a[static_cast<size_t>(i)].get<double>();
  return v;
}

}  // namespace

Vector7d FrankaModel::friction(const Vector7d& dq) const {
  Vector7d f;
  for (int j = 0; j < 7; ++j) {
    const double p1 = friction_phi1[j], p2 = friction_phi2[j], p3 = friction_phi3[j];
    f[j] = p1 / (1.0 + std::exp(-p2 * (dq[j] + p3))) - friction_at_rest_offset[j];
  }
  return f;
}

FrankaModel make_franka_model(const FrankaModelOptions& opt) {
  if (!std::isfinite(opt.tool_mass) || opt.tool_mass < 0.0) {
    throw std::invalid_argument("make_franka_model: tool_mass must be finite and >= 0, got " +
                                std::to_string(opt.tool_mass));
  }
  if (!opt.tool_offset.allFinite() || !opt.gravity.allFinite()) {
    throw std::invalid_argument("make_franka_model: tool_offset and gravity must be finite");
  }
  const json data = json::parse(detail::kPandaJson);

  FrankaModel m;
  m.options = opt;
  m.q_ready = vec7(data, "q_ready");
  const json& lim = data.at("limits");
  m.q_min = vec7(lim, "q_min");
  m.q_max = vec7(lim, "q_max");
  m.dq_max = vec7(lim, "qdot_max");
  m.ddq_max = vec7(lim, "qddot_max");
  m.tau_max = vec7(lim, "tau_max");
  m.cartesian_velocity_max = lim.at("cartesian").at("pdot_max").get<double>();
  m.cartesian_acceleration_max = lim.at("cartesian").at("pddot_max").get<double>();
  const json& fr = data.at("friction");
  m.friction_phi1 = vec7(fr, "phi1");
  m.friction_phi2 = vec7(fr, "phi2");
  m.friction_phi3 = vec7(fr, "phi3");
  for (int j = 0; j < 7; ++j)
    m.friction_at_rest_offset[j] =
        m.friction_phi1[j] / (1.0 + std::exp(-m.friction_phi2[j] * m.friction_phi3[j]));

  auto chain = std::make_shared<KDL::Chain>();
  const json& dh = data.at("dh");
  const json& links = data.at("links");
  for (size_t i = 0; i < 7; ++i) {
    // Craig DH with theta = 0; the joint turns about the frame's own z axis (panda.md 5.4).
    const KDL::Frame f = KDL::Frame::DH_Craig1989(
        dh[i].at("a").get<double>(), dh[i].at("alpha").get<double>(), dh[i].at("d").get<double>(), 0.0);
    const json& l = links[i];
    const json& c = l.at("c");
    const json& I = l.at("I");
    // Barycentric inertia in DH frame i (Gaz et al. 2019, Table IX; panda.md 5.2).
    const KDL::RotationalInertia Ic(I.at("xx").get<double>(), I.at("yy").get<double>(),
                                    I.at("zz").get<double>(), I.at("xy").get<double>(),
                                    I.at("xz").get<double>(), I.at("yz").get<double>());
    const KDL::RigidBodyInertia rbi(
        l.at("m").get<double>(), KDL::Vector(c[0].get<double>(), c[1].get<double>(), c[2].get<double>()), Ic);
    chain->addSegment(KDL::Segment(
        "link" + std::to_string(i + 1),
        KDL::Joint("joint" + std::to_string(i + 1), f.p, f.M * KDL::Vector(0, 0, 1), KDL::Joint::RotAxis), f,
        rbi));
  }
  const json& fl = data.at("flange");
  chain->addSegment(
      KDL::Segment("flange", KDL::Joint("flange_fixed", KDL::Joint::Fixed),
                   KDL::Frame::DH_Craig1989(fl.at("a").get<double>(), fl.at("alpha").get<double>(),
                                            fl.at("d").get<double>(), fl.at("theta").get<double>())));
  // Endoscope: uniform thin rod from the flange origin to the tip, expressed in the tip frame
  // (KDL attaches a segment's inertia to its tip frame).
  const KDL::Vector tip(opt.tool_offset.x(), opt.tool_offset.y(), opt.tool_offset.z());
  const double len = opt.tool_offset.norm();
  KDL::RigidBodyInertia tool_inertia = KDL::RigidBodyInertia::Zero();
  if (opt.tool_mass > 0.0) {
    // Rod along z of a local frame, rotated onto the tool direction.
    const double it = opt.tool_mass * len * len / 12.0;
    const Eigen::Vector3d u = len > 0.0 ? Eigen::Vector3d(opt.tool_offset / len) : Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d Irod = it * (Eigen::Matrix3d::Identity() - u * u.transpose());
    const KDL::RotationalInertia Ic(Irod(0, 0), Irod(1, 1), Irod(2, 2), Irod(0, 1), Irod(0, 2), Irod(1, 2));
    tool_inertia = KDL::RigidBodyInertia(opt.tool_mass, tip * -0.5, Ic);
  }
  chain->addSegment(
      KDL::Segment("tool", KDL::Joint("tool_fixed", KDL::Joint::Fixed), KDL::Frame(tip), tool_inertia));
  m.n_joints = static_cast<int>(chain->getNrOfJoints());
  m.n_segments = static_cast<int>(chain->getNrOfSegments());
  m.chain = std::move(chain);
  return m;
}

}  // namespace fg
