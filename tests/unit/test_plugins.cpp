// Unit tests of the shipped plugins through their C ABI alone: each .so is
// opened with dlopen from SG_PLUGIN_DIR_FOR_TESTS, its descriptor checked, and
// evaluate driven with hand-made object views and a fake host whose services
// answer what each test sets. The loader itself is tested elsewhere, through
// the real loader and the fake plugins of tests/plugins.
#include <sg/plugin.h>

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#ifndef SG_PLUGIN_DIR_FOR_TESTS
#error "SG_PLUGIN_DIR_FOR_TESTS must name the directory holding the built plugins"
#endif

namespace {

constexpr sg_mode kCreate = SG_MODE_CREATE;
constexpr sg_mode kDestroy = SG_MODE_DESTROY;

double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

// ---------------------------------------------------------------------------
// Rotations, row-major body-to-world (column k = body axis k in world).

using Rotation = std::array<double, 9>;

Rotation identity() { return {1, 0, 0, 0, 1, 0, 0, 0, 1}; }

Rotation rot_x(double degrees) {
  const double c = std::cos(radians(degrees));
  const double s = std::sin(radians(degrees));
  return {1, 0, 0, 0, c, -s, 0, s, c};
}

Rotation rot_y(double degrees) {
  const double c = std::cos(radians(degrees));
  const double s = std::sin(radians(degrees));
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}

Rotation rot_z(double degrees) {
  const double c = std::cos(radians(degrees));
  const double s = std::sin(radians(degrees));
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

// a * b: b applied first, then a (both in the world frame).
Rotation operator*(const Rotation& a, const Rotation& b) {
  Rotation out{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) sum += a[3 * i + k] * b[3 * k + j];
      out[3 * i + j] = sum;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------
// Object views.

using Position = std::array<double, 3>;

sg_object_view make_cube(uint32_t index, const Position& position = {0, 0, 0},
                         const Rotation& rotation = identity()) {
  sg_object_view view{};
  view.index = index;
  view.id = "cube";
  view.type = "cube";
  view.shape = SG_SHAPE_BOX;
  view.dims[0] = view.dims[1] = view.dims[2] = 0.05;
  for (int i = 0; i < 3; ++i) view.position[i] = position[i];
  for (int i = 0; i < 9; ++i) view.rotation[i] = rotation[i];
  return view;
}

sg_object_view make_gripper(uint32_t index, bool closed, const Position& position = {0, 0, 0}) {
  sg_object_view view{};
  view.index = index;
  view.id = "gripper_1";
  view.type = "gripper";
  view.shape = SG_SHAPE_POINT;
  for (int i = 0; i < 3; ++i) view.position[i] = position[i];
  const Rotation r = identity();
  for (int i = 0; i < 9; ++i) view.rotation[i] = r[i];
  view.is_gripper = 1;
  view.closed = closed ? 1 : 0;
  return view;
}

// ---------------------------------------------------------------------------
// A host whose services answer what the test sets, and record what was asked.

class FakeHost {
 public:
  // Answers.
  int32_t surface_distance_status = SG_OK;
  double surface_distance_m = 0.0;
  sg_contact_status support_status = SG_CONTACT_FOUND;
  sg_support_contact contact{0.0, 1.0, 0.0, 0.0};
  std::map<std::string, uint32_t> relation_ids;  // absent: UINT32_MAX
  std::map<std::tuple<uint32_t, uint32_t, uint32_t>, uint32_t> counts;  // (x, relation, role)

  // Questions.
  int surface_distance_calls = 0;
  int support_calls = 0;
  int count_calls = 0;
  uint32_t asked_a = UINT32_MAX;
  uint32_t asked_b = UINT32_MAX;
  double asked_max_tilt_rad = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> asked_relation_names;
  bool counted_missing_relation = false;

  void set_count(uint32_t x, uint32_t relation, uint32_t role, uint32_t n) {
    counts[{x, relation, role}] = n;
  }

  const sg_host* host() {
    host_ = sg_host{this, &FakeHost::surface_distance, &FakeHost::support_contact, &FakeHost::count_relations};
    return &host_;
  }

  // What create gets: relation_id only.
  const sg_create_host* create_host() {
    create_host_ = sg_create_host{reinterpret_cast<sg_create_context*>(this), &FakeHost::relation_id};
    return &create_host_;
  }

 private:
  static FakeHost& self(void* ctx) { return *static_cast<FakeHost*>(ctx); }

  static int32_t surface_distance(void* ctx, uint32_t a, uint32_t b, double* out) {
    FakeHost& h = self(ctx);
    ++h.surface_distance_calls;
    h.asked_a = a;
    h.asked_b = b;
    *out = h.surface_distance_m;
    return h.surface_distance_status;
  }

  static sg_contact_status support_contact(void* ctx, uint32_t upper, uint32_t lower, double max_tilt_rad,
                                           sg_support_contact* out) {
    FakeHost& h = self(ctx);
    ++h.support_calls;
    h.asked_a = upper;
    h.asked_b = lower;
    h.asked_max_tilt_rad = max_tilt_rad;
    if (h.support_status == SG_CONTACT_FOUND) *out = h.contact;
    return h.support_status;
  }

  static uint32_t count_relations(void* ctx, uint32_t x, sg_relation_id relation, sg_role role) {
    FakeHost& h = self(ctx);
    ++h.count_calls;
    if (relation == UINT32_MAX) h.counted_missing_relation = true;
    const auto found = h.counts.find({x, relation, role});
    return found == h.counts.end() ? 0u : found->second;
  }

  static sg_relation_id relation_id(sg_create_context* ctx, const char* name) {
    FakeHost& h = *reinterpret_cast<FakeHost*>(ctx);
    h.asked_relation_names.emplace_back(name);
    const auto found = h.relation_ids.find(name);
    return found == h.relation_ids.end() ? UINT32_MAX : found->second;
  }

  sg_host host_{};
  sg_create_host create_host_{};
};

// ---------------------------------------------------------------------------
// One plugin, opened from disk, with at most one instance.

class PluginUnderTest {
 public:
  explicit PluginUnderTest(std::string name) : name_(std::move(name)) {
    const std::string path = std::string(SG_PLUGIN_DIR_FOR_TESTS) + "/" + name_ + ".so";
    handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle_ == nullptr) {
      load_error_ = dlerror();
      return;
    }
    void* symbol = dlsym(handle_, SG_PLUGIN_ENTRY_SYMBOL);
    if (symbol == nullptr) {
      load_error_ = path + " exports no " SG_PLUGIN_ENTRY_SYMBOL;
      return;
    }
    descriptor_ = reinterpret_cast<sg_plugin_entry_fn>(symbol)();
    if (descriptor_ == nullptr) load_error_ = path + ": sg_plugin_entry returned NULL";
  }

  ~PluginUnderTest() {
    destroy_instance();
    if (handle_ != nullptr) dlclose(handle_);
  }

  PluginUnderTest(const PluginUnderTest&) = delete;
  PluginUnderTest& operator=(const PluginUnderTest&) = delete;

  bool loaded() const { return descriptor_ != nullptr; }
  const std::string& load_error() const { return load_error_; }
  const sg_plugin& descriptor() const { return *descriptor_; }

  // The values a config that names no key resolves to.
  std::vector<sg_param_value> defaults() const {
    std::vector<sg_param_value> values;
    for (uint32_t i = 0; i < descriptor_->param_count; ++i) {
      values.push_back({descriptor_->params[i].default_create,
                        descriptor_->params[i].default_destroy});
    }
    return values;
  }

  // Replaces any previous instance. On failure the plugin's sentence is in error().
  int32_t create(const std::vector<sg_param_value>& values, const sg_create_host* host = nullptr) {
    destroy_instance();
    error_.assign(256, '\0');
    const int32_t status =
        descriptor_->create(values.empty() ? nullptr : values.data(),
                            static_cast<uint32_t>(values.size()), host, &instance_, error_.data(),
                            error_.size());
    error_.resize(std::char_traits<char>::length(error_.c_str()));
    if (status != SG_OK) instance_ = nullptr;
    return status;
  }

  int32_t create_with_defaults(const sg_create_host* host = nullptr) { return create(defaults(), host); }

  const std::string& error() const { return error_; }
  void* instance() const { return instance_; }

  uint32_t relation(std::string_view name) const {
    for (uint32_t i = 0; i < descriptor_->relation_count; ++i) {
      if (name == descriptor_->relations[i].name) return i;
    }
    ADD_FAILURE() << name_ << " decides no relation " << name;
    return UINT32_MAX;
  }

  int32_t evaluate(std::string_view relation_name, sg_mode mode, const sg_object_view& subject,
                   const sg_object_view* object = nullptr, const sg_host* host = nullptr) const {
    return evaluate_index(relation(relation_name), mode, subject, object, host);
  }

  int32_t evaluate_index(uint32_t relation_index, sg_mode mode, const sg_object_view& subject,
                         const sg_object_view* object, const sg_host* host) const {
    return descriptor_->evaluate(instance_, relation_index, mode, &subject, object, host);
  }

  // The relations among `names` that hold, comma-separated in the order given;
  // an error status shows as "error <n>".
  std::string holding_set(const std::vector<std::string>& names, sg_mode mode,
                          const sg_object_view& subject, const sg_object_view* object = nullptr,
                          const sg_host* host = nullptr) const {
    std::string out;
    for (const std::string& name : names) {
      const int32_t status = evaluate(name, mode, subject, object, host);
      if (status < 0) return "error " + std::to_string(status);
      if (status == SG_HOLDS) out += (out.empty() ? "" : ",") + name;
    }
    return out;
  }

  // As the host asks it: a plugin without reach reaches 0.
  double reach(std::string_view relation_name) const {
    const sg_relation_index r = relation(relation_name);
    return descriptor_->reach != nullptr ? descriptor_->reach(instance_, r) : 0.0;
  }

 private:
  void destroy_instance() {
    if (instance_ != nullptr && descriptor_->destroy != nullptr) descriptor_->destroy(instance_);
    instance_ = nullptr;
  }

  std::string name_;
  void* handle_ = nullptr;
  const sg_plugin* descriptor_ = nullptr;
  void* instance_ = nullptr;
  std::string load_error_;
  std::string error_;
};

struct ExpectedParam {
  const char* name;
  uint32_t kind;
  double default_create;
  double default_destroy;
  double min;
  double max;
};

void expect_params(const sg_plugin& plugin, const std::vector<ExpectedParam>& expected) {
  ASSERT_EQ(plugin.param_count, expected.size());
  for (uint32_t i = 0; i < plugin.param_count; ++i) {
    const sg_param_spec& spec = plugin.params[i];
    SCOPED_TRACE(expected[i].name);
    EXPECT_STREQ(spec.name, expected[i].name);
    EXPECT_EQ(spec.kind, expected[i].kind);
    EXPECT_EQ(spec.default_create, expected[i].default_create);
    EXPECT_EQ(spec.default_destroy, expected[i].default_destroy);
    EXPECT_EQ(spec.min, expected[i].min);
    EXPECT_EQ(spec.max, expected[i].max);
    ASSERT_NE(spec.help, nullptr);
    EXPECT_GT(std::string_view(spec.help).size(), 0u);
  }
}

void expect_relations(const sg_plugin& plugin, const std::vector<std::string>& expected) {
  ASSERT_EQ(plugin.relation_count, expected.size());
  for (uint32_t i = 0; i < plugin.relation_count; ++i) {
    EXPECT_EQ(plugin.relations[i].name, expected[i]);
  }
}

// ---------------------------------------------------------------------------
// What every plugin owes the loader.

class EveryPlugin : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryPlugin, DescriptorMatchesTheAbiAndItsFileName) {
  PluginUnderTest sut(GetParam());
  ASSERT_TRUE(sut.loaded()) << sut.load_error();
  const sg_plugin& d = sut.descriptor();
  EXPECT_EQ(d.abi_version, SG_PLUGIN_ABI_VERSION);
  EXPECT_EQ(d.struct_size, sizeof(sg_plugin));
  EXPECT_STREQ(d.name, GetParam());
  ASSERT_NE(d.version, nullptr);
  EXPECT_TRUE(d.kind == SG_KIND_ATTRIBUTE || d.kind == SG_KIND_PREDICATE ||
              d.kind == SG_KIND_DERIVED);
  EXPECT_NE(d.create, nullptr);
  EXPECT_NE(d.evaluate, nullptr);
  // reach is optional, but a predicate without one would never be paired.
  if (d.kind == SG_KIND_PREDICATE) {
    EXPECT_NE(d.reach, nullptr);
  }
  EXPECT_NE(d.destroy, nullptr);
  ASSERT_GT(d.relation_count, 0u);
  ASSERT_NE(d.relations, nullptr);
  if (d.param_count > 0) {
    ASSERT_NE(d.params, nullptr);
  }
}

TEST_P(EveryPlugin, DefaultsAreInRangeAndCreateIsStricterThanDestroy) {
  PluginUnderTest sut(GetParam());
  ASSERT_TRUE(sut.loaded()) << sut.load_error();
  for (uint32_t i = 0; i < sut.descriptor().param_count; ++i) {
    const sg_param_spec& spec = sut.descriptor().params[i];
    SCOPED_TRACE(spec.name);
    EXPECT_LE(spec.min, spec.default_create);
    EXPECT_LE(spec.default_create, spec.max);
    EXPECT_LE(spec.min, spec.default_destroy);
    EXPECT_LE(spec.default_destroy, spec.max);
    if (spec.kind == SG_PARAM_UPPER) {
      EXPECT_LE(spec.default_create, spec.default_destroy);
    }
    if (spec.kind == SG_PARAM_LOWER) {
      EXPECT_GE(spec.default_create, spec.default_destroy);
    }
  }
}

TEST_P(EveryPlugin, CreatesWithDefaultsAndRejectsAWrongValueCount) {
  PluginUnderTest sut(GetParam());
  ASSERT_TRUE(sut.loaded()) << sut.load_error();
  FakeHost fake;
  EXPECT_EQ(sut.create_with_defaults(fake.create_host()), SG_OK) << sut.error();

  std::vector<sg_param_value> one_too_many = sut.defaults();
  one_too_many.push_back({0.0, 0.0});
  EXPECT_EQ(sut.create(one_too_many, fake.create_host()), SG_ERR_PARAM);
  EXPECT_NE(sut.error(), "");
}

TEST_P(EveryPlugin, EvaluateRejectsAnUnknownRelationOrMode) {
  PluginUnderTest sut(GetParam());
  ASSERT_TRUE(sut.loaded()) << sut.load_error();
  FakeHost fake;
  ASSERT_EQ(sut.create_with_defaults(fake.create_host()), SG_OK) << sut.error();
  const sg_object_view upper = make_cube(1, {0, 0, 0.075});
  const sg_object_view lower = make_cube(2, {0, 0, 0.025});
  const sg_object_view* object = sut.descriptor().kind == SG_KIND_PREDICATE ? &lower : nullptr;

  EXPECT_EQ(sut.evaluate_index(sut.descriptor().relation_count, kCreate, upper, object, fake.host()),
            SG_ERR_STATE);
  EXPECT_EQ(sut.evaluate_index(0, static_cast<sg_mode>(2), upper, object, fake.host()), SG_ERR_STATE);
}

TEST_P(EveryPlugin, ExplainsWhatItEvaluatesUnderEveryHostAnswer) {
  PluginUnderTest sut(GetParam());
  ASSERT_TRUE(sut.loaded()) << sut.load_error();
  const sg_plugin& d = sut.descriptor();
  ASSERT_NE(d.explain, nullptr) << "every built-in plugin explains";
  FakeHost fake;
  fake.relation_ids = {{"on_top_of", 3}, {"holding", 5}};
  ASSERT_EQ(sut.create_with_defaults(fake.create_host()), SG_OK) << sut.error();
  const bool pair = d.kind == SG_KIND_PREDICATE;
  const std::vector<sg_object_view> views = {
      make_cube(1, {0, 0, 0.075}), make_cube(2, {0, 0, 0.025}), make_cube(3, {0, 0, 0.2}, rot_x(30)),
      make_cube(4, {0, 0, 0.2}, rot_y(90)), make_cube(5, {0, 0, 0.2}, rot_x(180)),
      make_gripper(6, true, {0, 0, 0.075}), make_gripper(7, false, {0, 0, 0.075})};
  // Host answers: a contact of each kind, distances, counts.
  struct Answer {
    sg_contact_status support;
    sg_support_contact contact;
    int32_t distance_status;
    double distance;
    uint32_t count;
  };
  const std::vector<Answer> answers = {
      {SG_CONTACT_FOUND, {0.0, 1.0, 0.0, 0.0}, SG_OK, 0.0, 0},
      {SG_CONTACT_FOUND, {0.012, 0.64, 0.01, 0.02}, SG_OK, 0.012, 1},
      {SG_CONTACT_FOUND, {-0.003, 0.05, 0.0, 0.0}, SG_OK, 0.5, 2},
      {SG_CONTACT_NONE, {}, SG_OK, 0.0, 0},
      {SG_CONTACT_NOT_APPLICABLE, {}, SG_OK, 0.0, 0},
      {SG_CONTACT_ERROR, {}, SG_ERR_STATE, 0.0, 0},
  };
  int explained = 0;
  for (const Answer& a : answers) {
    fake.support_status = a.support;
    fake.contact = a.contact;
    fake.surface_distance_status = a.distance_status;
    fake.surface_distance_m = a.distance;
    for (const sg_object_view& x : views) {
      for (uint32_t role = 0; role < 2; ++role) {
        for (uint32_t relation : {3u, 5u}) fake.set_count(x.index, relation, role, a.count);
      }
    }
    for (uint32_t r = 0; r < d.relation_count; ++r) {
      for (const sg_mode mode : {kCreate, kDestroy}) {
        for (const sg_object_view& subject : views) {
          for (const sg_object_view& object : views) {
            if (pair ? subject.index == object.index : &object != &views.front()) continue;
            const sg_object_view* o = pair ? &object : nullptr;
            const int32_t evaluated = sut.evaluate_index(r, mode, subject, o, fake.host());
            sg_explanation e;
            std::memset(&e, 0x5A, sizeof e);
            const int32_t v = d.explain(sut.instance(), r, mode, &subject, o, fake.host(), &e);
            ASSERT_EQ(v, evaluated) << d.relations[r].name << " " << subject.index << " " << object.index;
            if (v < 0) continue;
            ++explained;
            ASSERT_LE(e.measure_count, SG_EXPLAIN_MAX_MEASURES);
            ASSERT_NE(std::memchr(e.text, '\0', sizeof e.text), nullptr);
            bool unmet = false;
            for (uint32_t i = 0; i < e.measure_count; ++i) {
              ASSERT_NE(e.measures[i].name, nullptr);
              unmet = unmet || e.measures[i].met == 0;
            }
            if (v == SG_HOLDS) {
              EXPECT_FALSE(unmet) << d.relations[r].name;
            } else {
              EXPECT_TRUE(unmet || e.text[0] != '\0') << d.relations[r].name << ": does not hold, no reason";
            }
          }
        }
      }
    }
  }
  EXPECT_GT(explained, 0);
  // explain checks its call as evaluate does, and needs somewhere to write.
  const sg_object_view& upper = views[0];
  const sg_object_view* object = pair ? &views[1] : nullptr;
  sg_explanation e{};
  EXPECT_EQ(d.explain(sut.instance(), 0, kCreate, &upper, object, fake.host(), nullptr), SG_ERR_STATE);
  EXPECT_EQ(d.explain(sut.instance(), d.relation_count, kCreate, &upper, object, fake.host(), &e), SG_ERR_STATE);
  EXPECT_EQ(d.explain(sut.instance(), 0, static_cast<sg_mode>(2), &upper, object, fake.host(), &e), SG_ERR_STATE);
  EXPECT_EQ(d.explain(nullptr, 0, kCreate, &upper, object, fake.host(), &e), SG_ERR_STATE);
}

INSTANTIATE_TEST_SUITE_P(Shipped, EveryPlugin,
                         ::testing::Values("orientation", "gripper_state", "holding", "on_top_of",
                                           "close_to", "derived"));

// ---------------------------------------------------------------------------
// orientation

const std::vector<std::string> kOrientations = {"upright", "on_a_side", "upside_down"};

class OrientationPlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(sut.loaded()) << sut.load_error();
    ASSERT_EQ(sut.create_with_defaults(), SG_OK) << sut.error();
  }

  // Which of the three orientations hold for a cube of that rotation.
  std::string orientations(const Rotation& rotation, sg_mode mode) const {
    return sut.holding_set(kOrientations, mode, make_cube(3, {0, 0, 0.025}, rotation));
  }

  PluginUnderTest sut{"orientation"};
};

TEST_F(OrientationPlugin, Descriptor) {
  EXPECT_EQ(sut.descriptor().kind, SG_KIND_ATTRIBUTE);
  expect_relations(sut.descriptor(), kOrientations);
  expect_params(sut.descriptor(), {{"upright_deg", SG_PARAM_UPPER, 10, 25, 0, 90},
                                   {"on_a_side_deg", SG_PARAM_UPPER, 10, 25, 0, 90},
                                   {"upside_down_deg", SG_PARAM_UPPER, 10, 25, 0, 90}});
}

TEST_F(OrientationPlugin, AttributesHaveNoReach) {
  for (const std::string& name : kOrientations) EXPECT_EQ(sut.reach(name), 0.0);
}

TEST_F(OrientationPlugin, UnrotatedCubeIsUprightOnly) {
  EXPECT_EQ(orientations(identity(), kCreate), "upright");
  EXPECT_EQ(orientations(identity(), kDestroy), "upright");
}

TEST_F(OrientationPlugin, CubeRotatedAboutZOnlyStaysUpright) {
  for (const double degrees : {30.0, 90.0, 137.0, 180.0, -60.0}) {
    SCOPED_TRACE(degrees);
    EXPECT_EQ(orientations(rot_z(degrees), kCreate), "upright");
    EXPECT_EQ(orientations(rot_z(degrees), kDestroy), "upright");
  }
}

TEST_F(OrientationPlugin, TiltBetweenCreateAndDestroyKeepsUprightButDoesNotCreateIt) {
  for (const Rotation& tilt : {rot_x(15), rot_y(15), rot_x(-15), rot_z(70) * rot_y(15)}) {
    EXPECT_EQ(orientations(tilt, kCreate), "");
    EXPECT_EQ(orientations(tilt, kDestroy), "upright");
  }
}

TEST_F(OrientationPlugin, TiltBeyondDestroyIsNoLongerUpright) {
  EXPECT_EQ(orientations(rot_x(30), kCreate), "");
  EXPECT_EQ(orientations(rot_x(30), kDestroy), "");
}

TEST_F(OrientationPlugin, UprightHoldsExactlyAtEitherThreshold) {
  EXPECT_EQ(orientations(rot_x(10), kCreate), "upright");
  EXPECT_EQ(orientations(rot_x(10.001), kCreate), "");
  EXPECT_EQ(orientations(rot_y(25), kDestroy), "upright");
  EXPECT_EQ(orientations(rot_y(25.001), kDestroy), "");
}

TEST_F(OrientationPlugin, CubeOnItsSideByRotationAboutX) {
  for (const double degrees : {90.0, -90.0}) {
    SCOPED_TRACE(degrees);
    EXPECT_EQ(orientations(rot_x(degrees), kCreate), "on_a_side");
    EXPECT_EQ(orientations(rot_x(degrees), kDestroy), "on_a_side");
  }
}

TEST_F(OrientationPlugin, CubeOnItsSideByRotationAboutY) {
  for (const double degrees : {90.0, -90.0}) {
    SCOPED_TRACE(degrees);
    EXPECT_EQ(orientations(rot_y(degrees), kCreate), "on_a_side");
    EXPECT_EQ(orientations(rot_y(degrees), kDestroy), "on_a_side");
  }
}

TEST_F(OrientationPlugin, OnASideBandsAndEdges) {
  // Body y is 15 degrees off the vertical: kept, not created.
  EXPECT_EQ(orientations(rot_x(105), kCreate), "");
  EXPECT_EQ(orientations(rot_x(105), kDestroy), "on_a_side");
  EXPECT_EQ(orientations(rot_x(80), kCreate), "on_a_side");  // exactly 10 off
  EXPECT_EQ(orientations(rot_x(79.999), kCreate), "");
  EXPECT_EQ(orientations(rot_y(-65), kDestroy), "on_a_side");  // body x exactly 25 off
  EXPECT_EQ(orientations(rot_y(-64.999), kDestroy), "");
}

TEST_F(OrientationPlugin, NinetyAboutXThenThirtyAboutWorldZIsStillOnASide) {
  const Rotation turned_on_the_table = rot_z(30) * rot_x(90);
  EXPECT_EQ(orientations(turned_on_the_table, kCreate), "on_a_side");
  EXPECT_EQ(orientations(turned_on_the_table, kDestroy), "on_a_side");
}

TEST_F(OrientationPlugin, NinetyAboutXThenThirtyAboutItsOwnZTiltsItOffTheSide) {
  // About the body z axis, which lies horizontal: body y ends 30 degrees off
  // the vertical, beyond every band.
  const Rotation tilted = rot_x(90) * rot_z(30);
  EXPECT_EQ(orientations(tilted, kCreate), "");
  EXPECT_EQ(orientations(tilted, kDestroy), "");
}

TEST_F(OrientationPlugin, CubeUpsideDown) {
  for (const Rotation& flipped : {rot_x(180), rot_y(180), rot_z(40) * rot_x(180)}) {
    EXPECT_EQ(orientations(flipped, kCreate), "upside_down");
    EXPECT_EQ(orientations(flipped, kDestroy), "upside_down");
  }
}

TEST_F(OrientationPlugin, UpsideDownBandsAndEdges) {
  EXPECT_EQ(orientations(rot_x(165), kCreate), "");
  EXPECT_EQ(orientations(rot_x(165), kDestroy), "upside_down");
  EXPECT_EQ(orientations(rot_x(170), kCreate), "upside_down");
  EXPECT_EQ(orientations(rot_x(169.999), kCreate), "");
  EXPECT_EQ(orientations(rot_y(-155), kDestroy), "upside_down");
  EXPECT_EQ(orientations(rot_y(-154.999), kDestroy), "");
}

TEST_F(OrientationPlugin, CubeHalfWayThroughATiltIsNoneOfTheThree) {
  for (const Rotation& mid : {rot_x(45), rot_y(45), rot_x(-45), rot_x(135), rot_z(20) * rot_y(-45)}) {
    EXPECT_EQ(orientations(mid, kCreate), "");
    EXPECT_EQ(orientations(mid, kDestroy), "");
  }
}

TEST_F(OrientationPlugin, CustomThresholds) {
  ASSERT_EQ(sut.create({{5, 30}, {20, 40}, {5, 30}}), SG_OK) << sut.error();
  EXPECT_EQ(orientations(rot_x(6), kCreate), "");
  EXPECT_EQ(orientations(rot_x(6), kDestroy), "upright");
  EXPECT_EQ(orientations(rot_x(29), kDestroy), "upright");
  EXPECT_EQ(orientations(rot_x(31), kDestroy), "");
  EXPECT_EQ(orientations(rot_x(75), kCreate), "on_a_side");  // 15 off, within 20
  EXPECT_EQ(orientations(rot_x(51), kCreate), "");           // 39 off
  EXPECT_EQ(orientations(rot_x(51), kDestroy), "on_a_side");
  EXPECT_EQ(orientations(rot_x(49), kDestroy), "");  // 41 off the side, 49 off upright
  EXPECT_EQ(orientations(rot_x(174), kCreate), "");
  EXPECT_EQ(orientations(rot_x(174), kDestroy), "upside_down");
}

TEST_F(OrientationPlugin, CreateRejectsUprightAndOnASideBandsThatCouldOverlap) {
  EXPECT_EQ(sut.create({{10, 50}, {10, 40}, {10, 25}}), SG_ERR_PARAM);
  EXPECT_NE(sut.error().find("upright_deg"), std::string::npos) << sut.error();
  EXPECT_NE(sut.error().find("on_a_side_deg"), std::string::npos) << sut.error();
  EXPECT_NE(sut.error().find("90"), std::string::npos) << sut.error();
}

TEST_F(OrientationPlugin, CreateRejectsUpsideDownAndOnASideBandsThatCouldOverlap) {
  EXPECT_EQ(sut.create({{10, 25}, {10, 45}, {10, 45}}), SG_ERR_PARAM);
  EXPECT_NE(sut.error().find("upside_down_deg"), std::string::npos) << sut.error();
  EXPECT_NE(sut.error().find("on_a_side_deg"), std::string::npos) << sut.error();
}

TEST_F(OrientationPlugin, CreateAcceptsBandsJustShortOfOverlapping) {
  EXPECT_EQ(sut.create({{10, 49.5}, {10, 40}, {10, 49.5}}), SG_OK) << sut.error();
}

TEST_F(OrientationPlugin, CreateRejectsACreateThresholdLooserThanItsDestroy) {
  EXPECT_EQ(sut.create({{30, 20}, {10, 25}, {10, 25}}), SG_ERR_PARAM);
  EXPECT_NE(sut.error().find("upright_deg"), std::string::npos) << sut.error();
}

TEST_F(OrientationPlugin, RotationEntriesAFewUlpsBeyondOneAreClamped) {
  const double past_one = std::nextafter(1.0, 2.0);
  Rotation upright = identity();
  upright[8] = past_one;
  EXPECT_EQ(orientations(upright, kCreate), "upright");
  Rotation flipped = rot_x(180);
  flipped[8] = -past_one;
  EXPECT_EQ(orientations(flipped, kCreate), "upside_down");
  Rotation side = rot_x(90);
  side[7] = past_one;
  EXPECT_EQ(orientations(side, kCreate), "on_a_side");
}

TEST_F(OrientationPlugin, NonFiniteRotationIsAnError) {
  Rotation broken = identity();
  broken[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sut.evaluate("on_a_side", kCreate, make_cube(3, {0, 0, 0}, broken)), SG_ERR_STATE);
}

// ---------------------------------------------------------------------------
// gripper_state

const std::vector<std::string> kGripperStates = {"open", "closed"};

class GripperStatePlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(sut.loaded()) << sut.load_error();
    ASSERT_EQ(sut.create_with_defaults(), SG_OK) << sut.error();
  }
  std::string states(const sg_object_view& view, sg_mode mode) const {
    return sut.holding_set(kGripperStates, mode, view);
  }
  PluginUnderTest sut{"gripper_state"};
};

TEST_F(GripperStatePlugin, Descriptor) {
  EXPECT_EQ(sut.descriptor().kind, SG_KIND_ATTRIBUTE);
  expect_relations(sut.descriptor(), kGripperStates);
  expect_params(sut.descriptor(), {});
}

TEST_F(GripperStatePlugin, AttributesHaveNoReach) {
  for (const std::string& name : kGripperStates) EXPECT_EQ(sut.reach(name), 0.0);
}

TEST_F(GripperStatePlugin, OpenGripperIsOpenOnly) {
  EXPECT_EQ(states(make_gripper(0, false), kCreate), "open");
  EXPECT_EQ(states(make_gripper(0, false), kDestroy), "open");
}

TEST_F(GripperStatePlugin, ClosedGripperIsClosedOnly) {
  EXPECT_EQ(states(make_gripper(0, true), kCreate), "closed");
  EXPECT_EQ(states(make_gripper(0, true), kDestroy), "closed");
}

TEST_F(GripperStatePlugin, NonGripperIsNeitherWhateverItsFlag) {
  sg_object_view cube = make_cube(4);
  EXPECT_EQ(states(cube, kCreate), "");
  cube.closed = 1;
  EXPECT_EQ(states(cube, kCreate), "");
  EXPECT_EQ(states(cube, kDestroy), "");
}

// ---------------------------------------------------------------------------
// holding

class HoldingPlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(sut.loaded()) << sut.load_error();
    ASSERT_EQ(sut.create_with_defaults(), SG_OK) << sut.error();
  }
  // holding(gripper at the origin, cube at `offset`).
  int32_t holds(bool closed, const Position& offset, sg_mode mode) const {
    const sg_object_view gripper = make_gripper(0, closed, {0, 0, 0});
    const sg_object_view cube = make_cube(1, offset);
    return sut.evaluate("holding", mode, gripper, &cube);
  }
  PluginUnderTest sut{"holding"};
};

TEST_F(HoldingPlugin, Descriptor) {
  EXPECT_EQ(sut.descriptor().kind, SG_KIND_PREDICATE);
  expect_relations(sut.descriptor(), {"holding"});
  expect_params(sut.descriptor(), {{"surface_distance_m", SG_PARAM_UPPER, 0.0, 0.01, -1, 1}});
}

TEST_F(HoldingPlugin, ClosedGripperAtTheCentreHolds) {
  const sg_object_view gripper = make_gripper(0, true, {0.1, 0.2, 0.3});
  const sg_object_view cube = make_cube(1, {0.1, 0.2, 0.3});
  EXPECT_EQ(sut.evaluate("holding", kCreate, gripper, &cube), SG_HOLDS);
  EXPECT_EQ(sut.evaluate("holding", kDestroy, gripper, &cube), SG_HOLDS);
}

TEST_F(HoldingPlugin, OpenGripperAtTheCentreDoesNotHold) {
  EXPECT_EQ(holds(false, {0, 0, 0}, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(holds(false, {0, 0, 0}, kDestroy), SG_DOES_NOT_HOLD);
}

TEST_F(HoldingPlugin, AToolPointAnywhereInsideHolds) {
  // Near a corner of the 5 cm cube, 1 mm inside every face: the old rule
  // (3 cm from the centre) would have let it go.
  EXPECT_EQ(holds(true, {0.024, 0.024, 0.024}, kCreate), SG_HOLDS);
  EXPECT_EQ(holds(true, {-0.024, 0.024, -0.024}, kCreate), SG_HOLDS);
}

TEST_F(HoldingPlugin, JustOutsideKeepsButDoesNotCreate) {
  // The tool point 5 mm outside a face: between create (0) and destroy (1 cm).
  EXPECT_EQ(holds(true, {0.03, 0, 0}, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(holds(true, {0.03, 0, 0}, kDestroy), SG_HOLDS);
  EXPECT_EQ(holds(true, {0, 0, -0.03}, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(holds(true, {0, 0, -0.03}, kDestroy), SG_HOLDS);
}

TEST_F(HoldingPlugin, HoldsUpToEitherThreshold) {
  EXPECT_EQ(holds(true, {0.025, 0, 0}, kCreate), SG_HOLDS) << "on the surface";
  EXPECT_EQ(holds(true, {0.0251, 0, 0}, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(holds(true, {0, 0.0349, 0}, kDestroy), SG_HOLDS);
  EXPECT_EQ(holds(true, {0, 0.0351, 0}, kDestroy), SG_DOES_NOT_HOLD);
}

TEST_F(HoldingPlugin, OutsideACornerTheDistanceIsEuclidean) {
  // 7 mm beyond three faces at once: each axis within 1 cm, the distance
  // to the corner 12 mm, beyond destroy.
  EXPECT_EQ(holds(true, {0.032, 0.032, 0.032}, kDestroy), SG_DOES_NOT_HOLD);
  // 5 mm beyond three faces: 8.7 mm from the corner.
  EXPECT_EQ(holds(true, {0.03, 0.03, 0.03}, kDestroy), SG_HOLDS);
}

// Every shape, grasped away from its centre (the tool point at the origin).
TEST_F(HoldingPlugin, EveryShapeIsHeldWhereverItIsGrasped) {
  const sg_object_view gripper = make_gripper(0, true);
  auto shaped = [](sg_shape shape, std::array<double, 3> dims, const Position& centre, const Rotation& r) {
    sg_object_view v = make_cube(1, centre, r);
    v.shape = shape;
    for (int k = 0; k < 3; ++k) v.dims[k] = dims[k];
    return v;
  };
  auto verdict = [&](const sg_object_view& x) { return sut.evaluate("holding", kCreate, gripper, &x); };
  // A 40 cm plank grasped 1 cm from its end.
  EXPECT_EQ(verdict(shaped(SG_SHAPE_BOX, {0.4, 0.05, 0.02}, {0.19, 0, 0}, identity())), SG_HOLDS);
  EXPECT_EQ(verdict(shaped(SG_SHAPE_BOX, {0.4, 0.05, 0.02}, {0.21, 0, 0}, identity())), SG_DOES_NOT_HOLD);
  // A can (r 3 cm, 12 cm long) lying along x, grasped 5 cm off its centre
  // and 2 cm off its axis; and beside its curved surface.
  const Rotation lying = rot_y(90);
  EXPECT_EQ(verdict(shaped(SG_SHAPE_CYLINDER, {0.03, 0.12, 0}, {0.05, 0.02, 0}, lying)), SG_HOLDS);
  EXPECT_EQ(verdict(shaped(SG_SHAPE_CYLINDER, {0.03, 0.12, 0}, {0.05, 0.0301, 0}, lying)), SG_DOES_NOT_HOLD);
  // A cone (r 2.5 cm, h 5 cm, apex up): near its base rim it is inside,
  // beside its slant half-way up it is not (radius there 1.25 cm).
  EXPECT_EQ(verdict(shaped(SG_SHAPE_CONE, {0.025, 0.05, 0}, {0.02, 0, 0.024}, identity())), SG_HOLDS);
  EXPECT_EQ(verdict(shaped(SG_SHAPE_CONE, {0.025, 0.05, 0}, {0.015, 0, 0}, identity())), SG_DOES_NOT_HOLD);
  EXPECT_EQ(verdict(shaped(SG_SHAPE_CONE, {0.025, 0.05, 0}, {0.01, 0, 0}, identity())), SG_HOLDS);
  // A ball grasped off its centre.
  EXPECT_EQ(verdict(shaped(SG_SHAPE_SPHERE, {0.03, 0, 0}, {0.02, 0.02, 0}, identity())), SG_HOLDS);
  EXPECT_EQ(verdict(shaped(SG_SHAPE_SPHERE, {0.03, 0, 0}, {0.03, 0.03, 0}, identity())), SG_DOES_NOT_HOLD);
}

TEST_F(HoldingPlugin, OnlyAGripperHoldsAndNeverAnotherGripper) {
  const sg_object_view cube_a = make_cube(1);
  sg_object_view cube_b = make_cube(2);
  cube_b.closed = 1;  // a stray flag does not make a cube a gripper
  EXPECT_EQ(sut.evaluate("holding", kDestroy, cube_b, &cube_a), SG_DOES_NOT_HOLD);
  const sg_object_view gripper = make_gripper(0, true);
  const sg_object_view other_gripper = make_gripper(5, true);
  EXPECT_EQ(sut.evaluate("holding", kDestroy, gripper, &other_gripper), SG_DOES_NOT_HOLD);
}

TEST_F(HoldingPlugin, ReachIsTheDestroyDistanceOutsideTheSurface) {
  EXPECT_EQ(sut.reach("holding"), 0.01);
  ASSERT_EQ(sut.create({{-0.01, -0.005}}), SG_OK) << sut.error();
  EXPECT_EQ(sut.reach("holding"), 0.0) << "the tool point must be inside: nothing beyond the surface";
}

TEST_F(HoldingPlugin, CustomDistance) {
  // Held only 5 mm deep inside; let go 2 cm outside.
  ASSERT_EQ(sut.create({{-0.005, 0.02}}), SG_OK) << sut.error();
  EXPECT_EQ(holds(true, {0.021, 0, 0}, kCreate), SG_DOES_NOT_HOLD) << "4 mm inside";
  EXPECT_EQ(holds(true, {0.019, 0, 0}, kCreate), SG_HOLDS) << "6 mm inside";
  EXPECT_EQ(holds(true, {0.04, 0, 0}, kDestroy), SG_HOLDS);
  EXPECT_EQ(holds(true, {0.046, 0, 0}, kDestroy), SG_DOES_NOT_HOLD);
  EXPECT_EQ(sut.reach("holding"), 0.02);
}

// ---------------------------------------------------------------------------
// on_top_of

class OnTopOfPlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(sut.loaded()) << sut.load_error();
    ASSERT_EQ(sut.create_with_defaults(), SG_OK) << sut.error();
  }
  // on_top_of(upper cube 2, lower cube 5) with the contact the host reports.
  int32_t on_top(double gap, double overlap, sg_mode mode) {
    fake.contact.gap = gap;
    fake.contact.overlap_fraction = overlap;
    return sut.evaluate("on_top_of", mode, upper, &lower, fake.host());
  }
  PluginUnderTest sut{"on_top_of"};
  FakeHost fake;
  sg_object_view upper = make_cube(2, {0, 0, 0.075});
  sg_object_view lower = make_cube(5, {0, 0, 0.025});
};

TEST_F(OnTopOfPlugin, Descriptor) {
  EXPECT_EQ(sut.descriptor().kind, SG_KIND_PREDICATE);
  expect_relations(sut.descriptor(), {"on_top_of"});
  expect_params(sut.descriptor(), {{"contact_gap_m", SG_PARAM_UPPER, 0.005, 0.01, 0, 0.1},
                                   {"face_tilt_deg", SG_PARAM_UPPER, 10, 20, 0, 45},
                                   {"overlap_fraction", SG_PARAM_LOWER, 0.2, 0.1, 0, 1}});
}

TEST_F(OnTopOfPlugin, RestingCubeHoldsAndTheHostIsAskedForTheModesTilt) {
  EXPECT_EQ(on_top(0.0, 1.0, kCreate), SG_HOLDS);
  EXPECT_EQ(fake.asked_a, 2u);
  EXPECT_EQ(fake.asked_b, 5u);
  EXPECT_NEAR(fake.asked_max_tilt_rad, radians(10), 1e-12);
  EXPECT_EQ(on_top(0.0, 1.0, kDestroy), SG_HOLDS);
  EXPECT_NEAR(fake.asked_max_tilt_rad, radians(20), 1e-12);
}

TEST_F(OnTopOfPlugin, GapAboveTheFace) {
  EXPECT_EQ(on_top(0.007, 1.0, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(on_top(0.007, 1.0, kDestroy), SG_HOLDS);
  EXPECT_EQ(on_top(0.005, 1.0, kCreate), SG_HOLDS);  // exactly at create
  EXPECT_EQ(on_top(0.01, 1.0, kDestroy), SG_HOLDS);  // exactly at destroy
  EXPECT_EQ(on_top(0.0101, 1.0, kDestroy), SG_DOES_NOT_HOLD);
}

TEST_F(OnTopOfPlugin, GapBelowTheFaceCountsByItsSize) {
  EXPECT_EQ(on_top(-0.007, 1.0, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(on_top(-0.007, 1.0, kDestroy), SG_HOLDS);
  EXPECT_EQ(on_top(-0.005, 1.0, kCreate), SG_HOLDS);
  EXPECT_EQ(on_top(-0.01, 1.0, kDestroy), SG_HOLDS);
  EXPECT_EQ(on_top(-0.012, 1.0, kDestroy), SG_DOES_NOT_HOLD);
}

TEST_F(OnTopOfPlugin, OverlapFraction) {
  EXPECT_EQ(on_top(0.0, 0.15, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(on_top(0.0, 0.15, kDestroy), SG_HOLDS);
  EXPECT_EQ(on_top(0.0, 0.2, kCreate), SG_HOLDS);  // exactly at create
  EXPECT_EQ(on_top(0.0, 0.1, kDestroy), SG_HOLDS);  // exactly at destroy
  EXPECT_EQ(on_top(0.0, 0.09, kDestroy), SG_DOES_NOT_HOLD);
  EXPECT_EQ(on_top(0.005, 0.2, kCreate), SG_HOLDS);  // both at their limits
  EXPECT_EQ(on_top(0.02, 1.0, kDestroy), SG_DOES_NOT_HOLD);  // overlap alone is not enough
}

TEST_F(OnTopOfPlugin, NoSupportSurfacesFacingEachOtherDoesNotHold) {
  fake.support_status = SG_CONTACT_NONE;
  EXPECT_EQ(on_top(0.0, 1.0, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(on_top(0.0, 1.0, kDestroy), SG_DOES_NOT_HOLD);
  EXPECT_EQ(fake.support_calls, 2);
}

TEST_F(OnTopOfPlugin, HostErrorIsPassedOn) {
  fake.support_status = static_cast<sg_contact_status>(-7);  // a host error status
  EXPECT_EQ(on_top(0.0, 1.0, kCreate), -7);
}

TEST_F(OnTopOfPlugin, GrippersAreNeverOnTopOfOrUnderAnything) {
  const sg_object_view gripper = make_gripper(0, false, {0, 0, 0.06});
  EXPECT_EQ(sut.evaluate("on_top_of", kDestroy, gripper, &lower, fake.host()), SG_DOES_NOT_HOLD);
  const sg_object_view gripper_below = make_gripper(0, false, {0, 0, 0.0});
  EXPECT_EQ(sut.evaluate("on_top_of", kDestroy, upper, &gripper_below, fake.host()),
            SG_DOES_NOT_HOLD);
  EXPECT_EQ(fake.support_calls, 0);
}

TEST_F(OnTopOfPlugin, WhichOfThePairIsOnTopIsTheHostsAnswer) {
  // The host tells the reversed pair of a stack by the objects' extents
  // along the vertical (World.SupportContact...), not the plugin by the
  // centres: a plank resting on a block's edge has its centre below the
  // block's. With a host that finds contact, the plugin follows it.
  EXPECT_EQ(sut.evaluate("on_top_of", kDestroy, lower, &upper, fake.host()), SG_HOLDS);
  fake.support_status = SG_CONTACT_NONE;
  EXPECT_EQ(sut.evaluate("on_top_of", kDestroy, lower, &upper, fake.host()), SG_DOES_NOT_HOLD);
}

TEST_F(OnTopOfPlugin, ReachIsTheDestroyGap) { EXPECT_EQ(sut.reach("on_top_of"), 0.01); }

TEST_F(OnTopOfPlugin, CustomThresholds) {
  ASSERT_EQ(sut.create({{0.002, 0.004}, {5, 15}, {0.5, 0.3}}), SG_OK) << sut.error();
  EXPECT_EQ(on_top(0.003, 1.0, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(on_top(0.003, 1.0, kDestroy), SG_HOLDS);
  EXPECT_EQ(on_top(0.0, 0.4, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(on_top(0.0, 0.4, kDestroy), SG_HOLDS);
  EXPECT_NEAR(fake.asked_max_tilt_rad, radians(15), 1e-12);
  EXPECT_EQ(on_top(0.0, 1.0, kCreate), SG_HOLDS);
  EXPECT_NEAR(fake.asked_max_tilt_rad, radians(5), 1e-12);
  EXPECT_EQ(sut.reach("on_top_of"), 0.004);
}

TEST_F(OnTopOfPlugin, CreateRejectsAnOverlapWhoseCreateIsLooserThanItsDestroy) {
  EXPECT_EQ(sut.create({{0.005, 0.01}, {10, 20}, {0.1, 0.2}}), SG_ERR_PARAM);
  EXPECT_NE(sut.error().find("overlap_fraction"), std::string::npos) << sut.error();
}

// ---------------------------------------------------------------------------
// close_to

class CloseToPlugin : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(sut.loaded()) << sut.load_error(); }
  int32_t close(double distance, sg_mode mode) {
    fake.surface_distance_m = distance;
    return sut.evaluate("close_to", mode, a, &b, fake.host());
  }
  PluginUnderTest sut{"close_to"};
  FakeHost fake;
  sg_object_view a = make_cube(3, {0, 0, 0.025});
  sg_object_view b = make_cube(8, {0.1, 0, 0.025});
};

TEST_F(CloseToPlugin, Descriptor) {
  EXPECT_EQ(sut.descriptor().kind, SG_KIND_PREDICATE);
  expect_relations(sut.descriptor(), {"close_to"});
  expect_params(sut.descriptor(), {{"distance_m", SG_PARAM_UPPER, 0, 0, 0, 10}});
}

TEST_F(CloseToPlugin, DisabledByDefaultWithoutAskingTheHost) {
  ASSERT_EQ(sut.create_with_defaults(), SG_OK) << sut.error();
  EXPECT_EQ(close(0.0, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(close(0.0, kDestroy), SG_DOES_NOT_HOLD);
  EXPECT_EQ(fake.surface_distance_calls, 0);
  EXPECT_EQ(sut.reach("close_to"), 0.0);
}

TEST_F(CloseToPlugin, ZeroCreateThresholdDisablesWhateverTheDestroy) {
  ASSERT_EQ(sut.create({{0.0, 0.05}}), SG_OK) << sut.error();
  EXPECT_EQ(close(0.0, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(close(0.0, kDestroy), SG_DOES_NOT_HOLD);
  EXPECT_EQ(fake.surface_distance_calls, 0);
  EXPECT_EQ(sut.reach("close_to"), 0.0);
}

TEST_F(CloseToPlugin, EnabledComparesTheSurfaceDistance) {
  ASSERT_EQ(sut.create({{0.02, 0.05}}), SG_OK) << sut.error();
  EXPECT_EQ(close(0.01, kCreate), SG_HOLDS);
  EXPECT_EQ(fake.asked_a, 3u);
  EXPECT_EQ(fake.asked_b, 8u);
  EXPECT_EQ(close(0.03, kCreate), SG_DOES_NOT_HOLD);
  EXPECT_EQ(close(0.03, kDestroy), SG_HOLDS);
  EXPECT_EQ(close(0.02, kCreate), SG_HOLDS);   // exactly at create
  EXPECT_EQ(close(0.05, kDestroy), SG_HOLDS);  // exactly at destroy
  EXPECT_EQ(close(0.0501, kDestroy), SG_DOES_NOT_HOLD);
  EXPECT_EQ(sut.reach("close_to"), 0.05);
}

TEST_F(CloseToPlugin, HostErrorIsPassedOn) {
  ASSERT_EQ(sut.create({{0.02, 0.05}}), SG_OK) << sut.error();
  fake.surface_distance_status = -5;
  EXPECT_EQ(close(0.0, kCreate), -5);
}

// ---------------------------------------------------------------------------
// derived

const std::vector<std::string> kDerived = {"held", "blocked", "stacked", "graspable"};

constexpr uint32_t kOnTopOfId = 4;
constexpr uint32_t kHoldingId = 11;
constexpr uint32_t kX = 6;

class DerivedPlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(sut.loaded()) << sut.load_error();
    fake.relation_ids = {{"on_top_of", kOnTopOfId}, {"holding", kHoldingId}};
    ASSERT_EQ(sut.create_with_defaults(fake.create_host()), SG_OK) << sut.error();
  }
  // The derived attributes of object kX given its relation counts.
  std::string derived(uint32_t in_support, uint32_t out_support, uint32_t in_grasp,
                      sg_mode mode = kCreate) {
    fake.counts.clear();
    fake.set_count(kX, kOnTopOfId, SG_ROLE_OBJECT, in_support);
    fake.set_count(kX, kOnTopOfId, SG_ROLE_SUBJECT, out_support);
    fake.set_count(kX, kHoldingId, SG_ROLE_OBJECT, in_grasp);
    // Noise the plugin must not read: other roles, relations and objects.
    fake.set_count(kX, kHoldingId, SG_ROLE_SUBJECT, 9);
    fake.set_count(kX + 1, kOnTopOfId, SG_ROLE_OBJECT, 9);
    fake.set_count(kX + 1, kHoldingId, SG_ROLE_OBJECT, 9);
    return sut.holding_set(kDerived, mode, make_cube(kX), nullptr, fake.host());
  }
  PluginUnderTest sut{"derived"};
  FakeHost fake;
};

TEST_F(DerivedPlugin, Descriptor) {
  EXPECT_EQ(sut.descriptor().kind, SG_KIND_DERIVED);
  expect_relations(sut.descriptor(), kDerived);
  expect_params(sut.descriptor(), {});
}

TEST_F(DerivedPlugin, DerivedAttributesHaveNoReach) {
  for (const std::string& name : kDerived) EXPECT_EQ(sut.reach(name), 0.0);
}

TEST_F(DerivedPlugin, CreateLooksUpOnTopOfAndHolding) {
  EXPECT_EQ(fake.asked_relation_names, (std::vector<std::string>{"on_top_of", "holding"}));
}

TEST_F(DerivedPlugin, CreateWithoutAHostFails) {
  EXPECT_LT(sut.create({}, nullptr), 0);
  EXPECT_NE(sut.error(), "");
}

struct DerivedCase {
  uint32_t in_support;   // on_top_of triplets with x as object (something on x)
  uint32_t out_support;  // on_top_of triplets with x as subject (x on something)
  uint32_t in_grasp;     // holding triplets with x as object
  const char* expected;
};

TEST_F(DerivedPlugin, EveryCombinationOfSupportAndGrasp) {
  const DerivedCase cases[] = {
      {0, 0, 0, "graspable"},       {0, 0, 1, "held"},
      {0, 1, 0, "stacked,graspable"}, {0, 1, 1, "held,stacked"},
      {1, 0, 0, "blocked"},         {1, 0, 1, "held,blocked"},
      {1, 1, 0, "blocked"},         {1, 1, 1, "held,blocked"},
      {2, 3, 2, "held,blocked"},    {0, 2, 0, "stacked,graspable"},
  };
  for (const DerivedCase& c : cases) {
    SCOPED_TRACE(testing::Message() << "in_support " << c.in_support << ", out_support "
                                    << c.out_support << ", in_grasp " << c.in_grasp);
    EXPECT_EQ(derived(c.in_support, c.out_support, c.in_grasp, kCreate), c.expected);
    EXPECT_EQ(derived(c.in_support, c.out_support, c.in_grasp, kDestroy), c.expected);
  }
}

// On the cycle a count that cannot change the answer is not asked (each is
// a host query); explain asks for it, to show it.
TEST_F(DerivedPlugin, EvaluateAsksOnlyTheCountsThatDecide) {
  derived(1, 1, 1);  // sets the counts: something on x, so stacked and graspable fail at once
  const sg_object_view x = make_cube(kX);
  for (const std::uint32_t relation : {2u, 3u}) {  // stacked, graspable
    SCOPED_TRACE(kDerived[relation]);
    fake.count_calls = 0;
    EXPECT_EQ(sut.evaluate_index(relation, kCreate, x, nullptr, fake.host()), SG_DOES_NOT_HOLD);
    EXPECT_EQ(fake.count_calls, 1);
    fake.count_calls = 0;
    sg_explanation out{};
    EXPECT_EQ(sut.descriptor().explain(sut.instance(), relation, kCreate, &x, nullptr, fake.host(), &out),
              SG_DOES_NOT_HOLD);
    EXPECT_EQ(fake.count_calls, 2);
    EXPECT_EQ(out.measure_count, 2u);
  }
}

TEST_F(DerivedPlugin, GripperHasNoneOfTheFour) {
  fake.set_count(0, kOnTopOfId, SG_ROLE_OBJECT, 0);
  EXPECT_EQ(sut.holding_set(kDerived, kCreate, make_gripper(0, true), nullptr, fake.host()), "");
  fake.set_count(0, kOnTopOfId, SG_ROLE_SUBJECT, 1);
  EXPECT_EQ(sut.holding_set(kDerived, kDestroy, make_gripper(0, false), nullptr, fake.host()), "");
}

TEST_F(DerivedPlugin, CellWithoutTheRelationsCountsZeroWithoutAskingForThem) {
  FakeHost bare;  // knows neither on_top_of nor holding
  ASSERT_EQ(sut.create({}, bare.create_host()), SG_OK) << sut.error();
  bare.set_count(kX, UINT32_MAX, SG_ROLE_OBJECT, 5);
  bare.set_count(kX, UINT32_MAX, SG_ROLE_SUBJECT, 5);
  EXPECT_EQ(sut.holding_set(kDerived, kCreate, make_cube(kX), nullptr, bare.host()), "graspable");
  EXPECT_FALSE(bare.counted_missing_relation);
}

}  // namespace
