// sg-sim --backend mujoco: the scene as an MJCF model, compiled from memory
// (MuJoCo's virtual file system), stepped at a fixed timestep; the grippers'
// hands follow the shared Plan.
//
// Why the hand is not a mocap body: MuJoCo gives a mocap body a pose but no
// velocity, so a friction contact between a moving mocap finger and a
// grasped object sees the finger as still and brakes the object. The hand is
// a free body instead, whose pose and velocity are set to the plan's before
// every step; contacts then see the real motion, and the fingers, on slide
// joints under it, squeeze with a force-limited actuator.

#include "sg/sim/mujoco_backend.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <utility>

#include "sg/number_text.hpp"

namespace sg::sim {

namespace {

constexpr double kPi = std::numbers::pi;
// Divergence: an object faster than this, or farther than this from where
// it started, has been thrown by the solver, not by the scenario.
constexpr double kMaxSpeedMps = 20.0;
constexpr double kMaxTravelM = 20.0;
// Objects starting deeper than this inside one another get a note.
constexpr double kPenetrationNoteM = 0.001;
// Finger actuators: stiff enough to reach the force limit on any object,
// damped so that a closing finger arrives at ~0.5 m/s.
constexpr double kFingerKp = 2000.0;  // N/m
constexpr double kFingerDamping = 20.0;  // N s/m
constexpr double kFingerMass = 0.05;  // kg
constexpr double kHandMass = 50.0;    // kg
// Small spheres round a cylinder's or cone's rims: MuJoCo 2.2 gives a convex
// pair (mesh-box, cylinder-box) a single contact point, on which a cone
// standing on a cube rocks; the spheres give it a support polygon.
constexpr int kRimSpheres = 8;

// 12 significant digits: the model text is read back by MuJoCo, and a value
// must survive the trip.
std::string num(double v) { return sg::number_text(v, 12); }

std::string vec(double a, double b, double c) { return num(a) + " " + num(b) + " " + num(c); }

std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// MuJoCo writes quaternions w, x, y, z.
std::string wxyz(const Eigen::Quaterniond& q) {
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

double half_width(const ObjectShape& g) {
  switch (g.shape) {
    case SG_SHAPE_BOX:
      return 0.5 * std::max(g.dims[0], g.dims[1]);
    case SG_SHAPE_CYLINDER:
    case SG_SHAPE_CONE:
    case SG_SHAPE_SPHERE:
      return g.dims[0];
    case SG_SHAPE_POINT:
      return 0;
  }
  return 0;
}

std::string mesh_name(const ObjectShape& g) { return "sg_cone_" + g.name; }

// The collision geoms of one object of this geometry, in its body frame.
std::string shape_geoms(const ObjectShape& g, double friction) {
  const std::string common = " friction=\"" + num(friction) + " 0.005 0.0001\"";
  std::string out;
  auto rim = [&](double radius, double z) {
    const double s = std::min(0.002, radius / 5);
    for (int k = 0; k < kRimSpheres; ++k) {
      const double a = 2 * kPi * k / kRimSpheres;
      out += "      <geom type=\"sphere\" size=\"" + num(s) + "\" pos=\"" +
             vec((radius - s) * std::cos(a), (radius - s) * std::sin(a), z + (z < 0 ? s : -s)) + "\"" + common +
             "/>\n";
    }
  };
  switch (g.shape) {
    case SG_SHAPE_BOX:
      out += "      <geom type=\"box\" size=\"" + vec(g.dims[0] / 2, g.dims[1] / 2, g.dims[2] / 2) + "\"" + common +
             "/>\n";
      break;
    case SG_SHAPE_CYLINDER:
      out += "      <geom type=\"cylinder\" size=\"" + num(g.dims[0]) + " " + num(g.dims[1] / 2) + "\"" + common +
             "/>\n";
      rim(g.dims[0], -g.dims[1] / 2);
      rim(g.dims[0], g.dims[1] / 2);
      break;
    case SG_SHAPE_CONE:
      out += "      <geom type=\"mesh\" mesh=\"" + xml_escaped(mesh_name(g)) + "\"" + common + "/>\n";
      rim(g.dims[0], -g.dims[1] / 2);
      break;
    case SG_SHAPE_SPHERE:
      out += "      <geom type=\"sphere\" size=\"" + num(g.dims[0]) + "\"" + common + "/>\n";
      break;
    case SG_SHAPE_POINT:
      break;
  }
  return out;
}

// A cone's convex hull: the apex and a 32-gon base, about the bounding-box
// centre (base at -h/2, apex at +h/2; MuJoCo keeps that placement when it
// re-centres the mesh on its centroid).
std::string cone_mesh(const ObjectShape& g) {
  constexpr int kBaseVertices = 32;
  const double r = g.dims[0];
  const double h = g.dims[1];
  std::string vertices = vec(0, 0, h / 2);
  for (int k = 0; k < kBaseVertices; ++k) {
    const double a = 2 * kPi * k / kBaseVertices;
    vertices += "  " + vec(r * std::cos(a), r * std::sin(a), -h / 2);
  }
  return "    <mesh name=\"" + xml_escaped(mesh_name(g)) + "\" vertex=\"" + vertices + "\"/>\n";
}

std::string inertial(const MassProperties& mp) {
  return "      <inertial pos=\"" + vec(mp.com.x(), mp.com.y(), mp.com.z()) + "\" mass=\"" + num(mp.mass) +
         "\" diaginertia=\"" + vec(mp.inertia.x(), mp.inertia.y(), mp.inertia.z()) + "\"/>\n";
}

std::string finger_joint_name(const std::string& gripper, bool left) {
  return gripper + (left ? "/finger_left" : "/finger_right");
}

// Hand body name: the gripper's id (its tool point).
std::string gripper_body(const ScenarioObject& o, double opening) {
  const MassProperties hand{kHandMass, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(kHandMass * 0.001)};
  const ObjectShape pad{"pad", SG_SHAPE_BOX, {2 * kPadHalfX, 2 * kPadHalfThickness, 2 * kPadHalfZ}, false};
  const MassProperties pad_mass = mass_properties(pad, kFingerMass);
  std::string out = "    <body name=\"" + xml_escaped(o.id) + "\" pos=\"" +
                    vec(o.position.x(), o.position.y(), o.position.z()) + "\" quat=\"" + wxyz(o.orientation) +
                    "\">\n      <joint type=\"free\"/>\n" + inertial(hand);
  for (const bool left : {true, false}) {
    const double side = left ? 1.0 : -1.0;
    // The finger's frame sits on the pad's inner face; its joint moves it
    // from there (0, open) towards the tool point (-opening, pads meeting).
    out += "      <body pos=\"" + vec(0, side * opening, 0) + "\">\n";
    out += "        <joint name=\"" + xml_escaped(finger_joint_name(o.id, left)) + "\" type=\"slide\" axis=\"" +
           vec(0, side, 0) + "\" limited=\"true\" range=\"" + num(-opening) + " 0\" damping=\"" +
           num(kFingerDamping) + "\"/>\n";
    out += "  " + inertial(pad_mass);
    out += "        <geom type=\"box\" size=\"" + vec(kPadHalfX, kPadHalfThickness, kPadHalfZ) + "\" pos=\"" +
           vec(0, side * kPadHalfThickness, 0) + "\" condim=\"4\" friction=\"" + num(kPadFriction) +
           " 0.02 0.0001\"/>\n";
    out += "      </body>\n";
  }
  out += "    </body>\n";
  return out;
}

}  // namespace

double solid_volume(const ObjectShape& g) {
  switch (g.shape) {
    case SG_SHAPE_BOX:
      return g.dims[0] * g.dims[1] * g.dims[2];
    case SG_SHAPE_CYLINDER:
      return kPi * g.dims[0] * g.dims[0] * g.dims[1];
    case SG_SHAPE_CONE:
      return kPi * g.dims[0] * g.dims[0] * g.dims[1] / 3;
    case SG_SHAPE_SPHERE:
      return 4.0 / 3.0 * kPi * g.dims[0] * g.dims[0] * g.dims[0];
    case SG_SHAPE_POINT:
      return 0;
  }
  return 0;
}

MassProperties mass_properties(const ObjectShape& g, double mass) {
  MassProperties mp;
  mp.mass = mass;
  const double a = g.dims[0], b = g.dims[1], c = g.dims[2];
  switch (g.shape) {
    case SG_SHAPE_BOX:
      mp.inertia = {mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12, mass * (a * a + b * b) / 12};
      break;
    case SG_SHAPE_CYLINDER: {
      const double r = a, h = b;
      const double ixx = mass * (3 * r * r + h * h) / 12;
      mp.inertia = {ixx, ixx, mass * r * r / 2};
      break;
    }
    case SG_SHAPE_CONE: {
      // Centroid a quarter of the height above the base: -h/4 about the
      // bounding-box centre.
      const double r = a, h = b;
      mp.com = {0, 0, -h / 4};
      const double ixx = mass * (3 * r * r / 20 + 3 * h * h / 80);
      mp.inertia = {ixx, ixx, 3 * mass * r * r / 10};
      break;
    }
    case SG_SHAPE_SPHERE:
      mp.inertia = Eigen::Vector3d::Constant(2 * mass * a * a / 5);
      break;
    case SG_SHAPE_POINT:
      break;
  }
  return mp;
}

double finger_opening(const Plan& plan) {
  double widest = 0;
  for (std::size_t i = 0; i < plan.objects().size(); ++i) {
    if (!plan.objects()[i].is_gripper) widest = std::max(widest, half_width(plan.geometry(i)));
  }
  return std::max(kMinFingerOpening, widest + kFingerClearance);
}

Expected<std::string> mujoco_mjcf(const Plan& plan) {
  const Scenario& sc = plan.scenario();
  const MujocoSettings& mj = sc.mujoco;
  std::string errors;
  const double opening = finger_opening(plan);

  std::string assets;
  std::vector<std::size_t> meshed;  // type indices with a cone mesh
  std::string bodies;
  std::string actuators;
  std::size_t n_objects = 0;
  for (std::size_t i = 0; i < sc.objects.size(); ++i) {
    const ScenarioObject& o = sc.objects[i];
    const PlannedObject& planned = plan.objects()[i];
    const ObjectShape& g = plan.geometry(i);
    if (planned.is_gripper) {
      bodies += gripper_body(o, opening);
      for (const bool left : {true, false}) {
        actuators += "    <position joint=\"" + xml_escaped(finger_joint_name(o.id, left)) + "\" kp=\"" +
                     num(kFingerKp) + "\" ctrllimited=\"true\" ctrlrange=\"" + num(-opening) +
                     " 0\" forcelimited=\"true\" forcerange=\"" + num(-mj.grip_force) + " " + num(mj.grip_force) +
                     "\"/>\n";
      }
      continue;
    }
    if (g.shape == SG_SHAPE_POINT) {
      errors += (errors.empty() ? "" : "\n") + sc.source.string() + ":" +
                std::to_string(o.type_line ? o.type_line : o.line) + ": '" + o.id + "' is a " + o.type +
                ", a point that is no gripper; the MuJoCo backend needs a solid (box, cylinder, cone, sphere)";
      continue;
    }
    ++n_objects;
    if (g.shape == SG_SHAPE_CONE && std::find(meshed.begin(), meshed.end(), planned.type) == meshed.end()) {
      meshed.push_back(planned.type);
      assets += cone_mesh(g);
    }
    const double mass = o.mass ? *o.mass : mj.density * solid_volume(g);
    bodies += "    <body name=\"" + xml_escaped(o.id) + "\" pos=\"" +
              vec(o.position.x(), o.position.y(), o.position.z()) + "\" quat=\"" + wxyz(o.orientation) +
              "\">\n      <joint type=\"free\"/>\n" + inertial(mass_properties(g, mass)) +
              shape_geoms(g, o.friction ? *o.friction : mj.friction) + "    </body>\n";
  }
  if (!errors.empty()) return Error{errors};

  // Room for every contact a cell of this size makes, generously.
  const std::size_t ncon = 100 + 40 * (n_objects + 2 * (sc.objects.size() - n_objects));
  std::string x = "<mujoco model=\"" + xml_escaped(sc.name) + "\">\n";
  x += "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  x += "  <option timestep=\"" + num(mj.timestep) +
       "\" gravity=\"0 0 -9.81\" integrator=\"Euler\" cone=\"elliptic\" impratio=\"10\" iterations=\"100\" noslip_iterations=\"20\"/>\n";
  x += "  <size nconmax=\"" + std::to_string(ncon) + "\" njmax=\"" + std::to_string(6 * ncon) + "\"/>\n";
  if (!assets.empty()) x += "  <asset>\n" + assets + "  </asset>\n";
  x += "  <worldbody>\n";
  x += "    <geom type=\"plane\" size=\"10 10 0.1\" pos=\"0 0 " + num(sc.table_z) + "\" friction=\"" +
       num(mj.friction) + " 0.005 0.0001\"/>\n";
  x += bodies;
  x += "  </worldbody>\n";
  if (!actuators.empty()) x += "  <actuator>\n" + actuators + "  </actuator>\n";
  x += "</mujoco>\n";
  return x;
}

// ---------------------------------------------------------------------------
// The player.

namespace {

// MuJoCo reports warnings through a global hook; sg-sim runs one simulation
// at a time on one thread, so one global sink will do.
std::string* g_warning_sink = nullptr;
void collect_warning(const char* message) {
  if (g_warning_sink != nullptr) *g_warning_sink += message;
}

struct ModelDeleter {
  void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const noexcept { mj_deleteData(d); }
};

struct Joint {
  int qpos = 0;  // qpos address
  int dof = 0;   // qvel address
};

}  // namespace

struct MujocoPlayer::Impl {
  explicit Impl(Plan p)
      : plan(std::move(p)),
        noise(plan.scenario()) {}

  Plan plan;
  MeasurementNoise noise;
  std::string mjcf;
  std::unique_ptr<mjModel, ModelDeleter> model;
  std::unique_ptr<mjData, DataDeleter> data;
  double dt = 0;
  int steps_per_frame = 1;
  std::uint64_t step_count = 0;
  std::uint64_t next_frame = 0;
  std::size_t next_event = 0;
  std::vector<int> body_ids;               // per scenario object
  std::vector<Joint> free_joint;           // per scenario object
  std::vector<std::array<int, 2>> fingers;  // per object: actuator ids (grippers), else -1
  std::vector<bool> present;
  std::vector<bool> closed;
  std::vector<std::vector<int>> geoms;  // per object: its geoms (to switch collisions on at appearance)
  std::vector<double> closed_target;
  std::vector<std::string> notes;
  std::string error;
  std::string warnings;
  int bad_qacc_seen = 0;

  const Scenario& scenario() const { return plan.scenario(); }

  void set_collisions(std::size_t object, bool on) {
    for (const int g : geoms[object]) {
      model->geom_contype[g] = on ? 1 : 0;
      model->geom_conaffinity[g] = on ? 1 : 0;
    }
  }

  void pin_to_start(std::size_t object) {
    const ScenarioObject& o = scenario().objects[object];
    const Joint j = free_joint[object];
    mjtNum* q = data->qpos + j.qpos;
    q[0] = o.position.x();
    q[1] = o.position.y();
    q[2] = o.position.z();
    q[3] = o.orientation.w();
    q[4] = o.orientation.x();
    q[5] = o.orientation.y();
    q[6] = o.orientation.z();
    std::fill(data->qvel + j.dof, data->qvel + j.dof + 6, 0.0);
  }

  void apply(const PlanEvent& e) {
    switch (e.kind) {
      case PlanEventKind::kAppear:
        present[e.object] = true;
        set_collisions(e.object, true);
        break;
      case PlanEventKind::kClose:
      case PlanEventKind::kOpen: {
        const bool closing = e.kind == PlanEventKind::kClose;
        closed[e.object] = closing;
        for (const int a : fingers[e.object]) data->ctrl[a] = closing ? closed_target[e.object] : 0.0;
        break;
      }
    }
  }

  // The hands on their plan: pose at t, velocity to reach the pose at t + dt.
  void drive_hands(double t) {
    for (std::size_t i = 0; i < plan.objects().size(); ++i) {
      if (!plan.objects()[i].is_gripper) continue;
      Eigen::Vector3d p0, p1;
      Eigen::Quaterniond q0, q1;
      plan.tool_pose(i, t, p0, q0);
      plan.tool_pose(i, t + dt, p1, q1);
      const Joint j = free_joint[i];
      mjtNum* q = data->qpos + j.qpos;
      q[0] = p0.x();
      q[1] = p0.y();
      q[2] = p0.z();
      q[3] = q0.w();
      q[4] = q0.x();
      q[5] = q0.y();
      q[6] = q0.z();
      const Eigen::Vector3d v = (p1 - p0) / dt;
      // A free joint's angular velocity is in the body's own frame.
      const Eigen::AngleAxisd turn((q0.conjugate() * q1).normalized());
      const Eigen::Vector3d w = turn.axis() * (turn.angle() / dt);
      mjtNum* qv = data->qvel + j.dof;
      for (int k = 0; k < 3; ++k) {
        qv[k] = v[k];
        qv[3 + k] = std::isfinite(w[k]) ? w[k] : 0.0;
      }
    }
  }

  void step_once() {
    const double t = static_cast<double>(step_count) * dt;
    const std::vector<PlanEvent>& events = plan.events();
    while (next_event < events.size() && events[next_event].t <= t + kTimeEpsilon) apply(events[next_event++]);
    drive_hands(t);
    for (std::size_t i = 0; i < present.size(); ++i) {
      if (!present[i]) pin_to_start(i);
    }
    mj_step(model.get(), data.get());
    ++step_count;
    // Still absent: not moved by this step either (it may appear now).
    for (std::size_t i = 0; i < present.size(); ++i) {
      if (!present[i]) pin_to_start(i);
    }
  }

  std::string body_label(int body) const {
    if (body == 0) return "the table";
    for (std::size_t i = 0; i < body_ids.size(); ++i) {
      if (body_ids[i] == body) return scenario().objects[i].id;
    }
    return body_label(model->body_parentid[body]) + "'s finger";
  }

  // Empty if the state is sound, else what went wrong.
  std::string divergence(double t) {
    const int bad = data->warning[mjWARN_BADQACC].number;
    if (bad > bad_qacc_seen) {
      bad_qacc_seen = bad;
      return "t=" + sg::fixed_text(t, 3) + " s: the physics diverged (MuJoCo: " +
             (warnings.empty() ? std::string("bad acceleration, state reset") : warnings) +
             "); objects placed inside each other, or a [mujoco] timestep too large?";
    }
    for (std::size_t i = 0; i < free_joint.size(); ++i) {
      if (plan.objects()[i].is_gripper) continue;
      const mjtNum* q = data->qpos + free_joint[i].qpos;
      const mjtNum* v = data->qvel + free_joint[i].dof;
      const ScenarioObject& o = scenario().objects[i];
      bool finite = true;
      for (int k = 0; k < 7; ++k) finite = finite && std::isfinite(q[k]);
      for (int k = 0; k < 6; ++k) finite = finite && std::isfinite(v[k]);
      if (!finite) {
        return "t=" + sg::fixed_text(t, 3) + " s: the physics diverged: " + o.id + "'s pose is not a number";
      }
      const double speed = Eigen::Vector3d(v[0], v[1], v[2]).norm();
      const double travel = (Eigen::Vector3d(q[0], q[1], q[2]) - o.position).norm();
      if (speed > kMaxSpeedMps || travel > kMaxTravelM) {
        return "t=" + sg::fixed_text(t, 3) + " s: the physics exploded: " + o.id + " moves at " + num(speed) +
               " m/s, " + num(travel) + " m from where it started (limits " + num(kMaxSpeedMps) + " m/s, " +
               num(kMaxTravelM) + " m); objects placed inside each other, or a [mujoco] timestep too large?";
      }
    }
    return {};
  }

  void note_initial_penetrations() {
    for (int c = 0; c < data->ncon; ++c) {
      const mjContact& con = data->contact[c];
      if (con.dist > -kPenetrationNoteM) continue;
      const int b1 = model->geom_bodyid[con.geom1];
      const int b2 = model->geom_bodyid[con.geom2];
      const std::string a = body_label(b1), b = body_label(b2);
      const std::string m = "t=0.000 s: " + a + " and " + b + " start " + sg::fixed_text(-con.dist * 1000, 3) +
                            " mm inside each other (MuJoCo's contact depth); MuJoCo pushes them apart";
      if (std::find(notes.begin(), notes.end(), m) == notes.end()) notes.push_back(m);
    }
  }
};

Expected<MujocoPlayer> MujocoPlayer::create(Plan plan) {
  auto impl = std::make_unique<Impl>(std::move(plan));
  Impl& s = *impl;
  const Scenario& sc = s.scenario();

  Expected<std::string> mjcf = mujoco_mjcf(s.plan);
  if (!mjcf) return mjcf.error();
  s.mjcf = std::move(mjcf).value();

  // A frame is a whole number of steps: the timestep, shortened to fit.
  const double frame_period = 1.0 / sc.rate_hz;
  s.steps_per_frame = std::max(1, static_cast<int>(std::ceil(frame_period / sc.mujoco.timestep - 1e-9)));
  s.dt = frame_period / s.steps_per_frame;

  mju_user_warning = collect_warning;
  g_warning_sink = &s.warnings;

  const auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kFile = "scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kFile, static_cast<int>(s.mjcf.size())) != 0) {
    return Error{sc.source.string() + ": MuJoCo's virtual file system refused the model (" +
                 std::to_string(s.mjcf.size()) + " bytes)"};
  }
  const int index = mj_findFileVFS(vfs.get(), kFile);
  std::memcpy(vfs->filedata[index], s.mjcf.data(), s.mjcf.size());
  char error[1000] = "";
  s.model.reset(mj_loadXML(kFile, vfs.get(), error, sizeof error));
  mj_deleteVFS(vfs.get());
  if (!s.model) {
    return Error{sc.source.string() + ": MuJoCo cannot build the model of this scenario (object and line as in the " +
                 "generated MJCF): " + std::string(error)};
  }
  s.model->opt.timestep = s.dt;
  s.data.reset(mj_makeData(s.model.get()));
  if (!s.data) return Error{sc.source.string() + ": MuJoCo cannot allocate the simulation data"};

  const std::size_t n = sc.objects.size();
  s.body_ids.resize(n);
  s.free_joint.resize(n);
  s.fingers.assign(n, {-1, -1});
  s.present.resize(n);
  s.closed.resize(n);
  s.geoms.resize(n);
  s.closed_target.assign(n, 0.0);
  const double opening = finger_opening(s.plan);
  for (std::size_t i = 0; i < n; ++i) {
    const ScenarioObject& o = sc.objects[i];
    const int body = mj_name2id(s.model.get(), mjOBJ_BODY, o.id.c_str());
    if (body < 0) return Error{sc.source.string() + ": internal: no MuJoCo body for '" + o.id + "'"};
    s.body_ids[i] = body;
    const int joint = s.model->body_jntadr[body];
    s.free_joint[i] = {s.model->jnt_qposadr[joint], s.model->jnt_dofadr[joint]};
    for (int g = 0; g < s.model->ngeom; ++g) {
      if (s.model->geom_bodyid[g] == body) s.geoms[i].push_back(g);
    }
    s.present[i] = s.plan.objects()[i].present_at_start;
    s.closed[i] = o.closed;
    if (s.plan.objects()[i].is_gripper) {
      for (int k = 0; k < 2; ++k) {
        const std::string name = finger_joint_name(o.id, k == 0);
        const int j = mj_name2id(s.model.get(), mjOBJ_JOINT, name.c_str());
        for (int a = 0; a < s.model->nu; ++a) {
          if (s.model->actuator_trnid[2 * static_cast<std::ptrdiff_t>(a)] == j)
            s.fingers[i][static_cast<std::size_t>(k)] = a;
        }
      }
      s.closed_target[i] = -opening;
      for (const int a : s.fingers[i]) s.data->ctrl[a] = o.closed ? -opening : 0.0;
    } else if (!s.present[i]) {
      s.set_collisions(i, false);
    }
  }
  // The hands and fingers are held up, as a robot arm holds its gripper:
  // their weight does not load what they touch (xfrc_applied persists from
  // step to step).
  for (int b = 1; b < s.model->nbody; ++b) {
    const int root = s.model->body_rootid[b];
    const auto object = std::find(s.body_ids.begin(), s.body_ids.end(), root) - s.body_ids.begin();
    if (object < static_cast<std::ptrdiff_t>(n) && s.plan.objects()[static_cast<std::size_t>(object)].is_gripper) {
      s.data->xfrc_applied[6 * b + 2] = -s.model->body_mass[b] * s.model->opt.gravity[2];
    }
  }
  s.drive_hands(0.0);
  mj_forward(s.model.get(), s.data.get());
  s.note_initial_penetrations();
  return MujocoPlayer(std::move(impl));
}

MujocoPlayer::MujocoPlayer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MujocoPlayer::MujocoPlayer(MujocoPlayer&&) noexcept = default;
MujocoPlayer& MujocoPlayer::operator=(MujocoPlayer&&) noexcept = default;
MujocoPlayer::~MujocoPlayer() {
  if (impl_ && g_warning_sink == &impl_->warnings) g_warning_sink = nullptr;
}

const Scenario& MujocoPlayer::scenario() const noexcept { return impl_->scenario(); }
double MujocoPlayer::end_time() const noexcept { return impl_->plan.end_time(); }
std::uint64_t MujocoPlayer::frame_count() const noexcept { return impl_->plan.frame_count(); }
std::uint64_t MujocoPlayer::frames_played() const noexcept { return impl_->next_frame; }
bool MujocoPlayer::done() const noexcept {
  return !impl_->error.empty() || impl_->next_frame >= impl_->plan.frame_count();
}
const std::string& MujocoPlayer::error() const noexcept { return impl_->error; }
const std::vector<std::string>& MujocoPlayer::notes() const noexcept { return impl_->notes; }
const std::vector<StepTime>& MujocoPlayer::timeline() const noexcept { return impl_->plan.timeline(); }
double MujocoPlayer::timestep() const noexcept { return impl_->dt; }
int MujocoPlayer::steps_per_frame() const noexcept { return impl_->steps_per_frame; }
const std::string& MujocoPlayer::mjcf() const noexcept { return impl_->mjcf; }

bool MujocoPlayer::next_frame(io::LogFrame& out) {
  Impl& s = *impl_;
  if (!s.error.empty()) return false;
  g_warning_sink = &s.warnings;
  const std::uint64_t k = s.next_frame++;
  const double t = s.plan.frame_time(k);
  // Frame 0 is the initial state; frame k follows k * steps_per_frame steps.
  const std::uint64_t target = k * static_cast<std::uint64_t>(s.steps_per_frame);
  while (s.step_count < target) {
    s.step_once();
    if (const std::string why = s.divergence(static_cast<double>(s.step_count) * s.dt); !why.empty()) {
      s.error = s.scenario().source.string() + ": " + why;
      return false;
    }
  }
  // Events at exactly this frame's time show in it, as in the kinematic
  // player (their physical effect starts with the next step).
  const std::vector<PlanEvent>& events = s.plan.events();
  while (s.next_event < events.size() && events[s.next_event].t <= t + kTimeEpsilon) s.apply(events[s.next_event++]);

  out.t_ns = s.plan.frame_time_ns(k);  // exact: written as it is
  out.line = 0;
  std::size_t n = 0;
  for (const bool p : s.present) n += p ? 1 : 0;
  out.objects.resize(n);
  std::size_t slot = 0;
  for (std::size_t i = 0; i < s.present.size(); ++i) {
    if (!s.present[i]) continue;
    const mjtNum* q = s.data->qpos + s.free_joint[i].qpos;
    Eigen::Vector3d p(q[0], q[1], q[2]);
    Eigen::Quaterniond r(q[3], q[4], q[5], q[6]);  // MuJoCo: w, x, y, z
    r.normalize();
    if (!s.noise.apply(p, r)) continue;  // missing from this frame
    const bool gripper = s.plan.objects()[i].is_gripper;
    write_log_object(out.objects[slot++], s.scenario().objects[i], p, r,
                     gripper ? static_cast<std::int8_t>(s.closed[i] ? 1 : 0) : static_cast<std::int8_t>(-1));
  }
  out.objects.resize(slot);
  return true;
}

}  // namespace sg::sim
