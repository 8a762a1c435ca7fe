// The model registry: every kind learns, saves and loads to the same f; names and errors; old files load.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lspbd/core/error.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/motion/registry.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using Eigen::VectorXd;

namespace {

// Four demos of xdot = -x + a little swirl from a ring of starts, 50 Hz for 3 s, with recorded velocities.
Demonstrations small_demos() {
  Demonstrations d;
  d.names = {"x", "y"};
  for (int k = 0; k < 4; ++k) {
    const double a = 0.3 + k * M_PI / 2;
    Demonstration demo;
    demo.id = k;
    demo.t = VectorXd::LinSpaced(151, 0.0, 3.0);
    demo.x.resize(151, 2);
    demo.xdot.resize(151, 2);
    for (int i = 0; i < 151; ++i) {
      const double t = demo.t(i), r = 10 * std::exp(-t), phi = a + 0.5 * t;
      demo.x.row(i) << r * std::cos(phi), r * std::sin(phi);
      demo.xdot.row(i) << -r * std::cos(phi) - 0.5 * r * std::sin(phi), -r * std::sin(phi) + 0.5 * r * std::cos(phi);
    }
    d.demos.push_back(demo);
  }
  return d;
}

LearnSettings settings_for(const ModelKind& k) {
  LearnSettings s;
  s.max_components = 3;
  if (k.learner == "lssvm") s.sigma = 3.0, s.C = 100.0;  // the formalisms have no rule of their own
  return s;
}

}  // namespace

TEST(Registry, NamesAreThePublicContract) {
  std::vector<std::string> names;
  for (const auto& k : model_kinds()) names.push_back(k.name);
  EXPECT_EQ(names, (std::vector<std::string>{"position", "ds1", "ds2", "prior-ds1", "stable-ds1", "gmr", "stable-ds2"}));
  EXPECT_TRUE(model_kind("stable-ds1").stable);
  EXPECT_TRUE(model_kind("stable-ds2").stable);
  EXPECT_EQ(model_kind("stable-ds2").type, ModelType::SecondOrderDs);
  EXPECT_FALSE(model_kind("ds2").stable);
  EXPECT_EQ(model_kind("ds2").type, ModelType::SecondOrderDs);
  for (const auto& k : model_kinds()) EXPECT_FALSE(k.description.empty()) << k.name;
}

TEST(Registry, UnknownNameListsEveryKind) {
  try {
    (void)model_kind("seds");
    FAIL();
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    for (const auto& k : model_kinds()) EXPECT_NE(what.find(k.name), std::string::npos) << what;
  }
}

TEST(Registry, FormalismsNeedSigmaAndC) {
  try {
    (void)learn_model("ds2", small_demos());
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ds2 needs --sigma and --C"), std::string::npos) << e.what();
  }
  LearnSettings half;
  half.sigma = 3.0;
  EXPECT_THROW((void)learn_model("stable-ds1", small_demos(), half), InvalidArgument);
}

TEST(Registry, EveryKindLearnsSavesAndLoadsToTheSameField) {
  const Demonstrations demos = small_demos();
  lspbd::test::TempDir dir;
  for (const auto& k : model_kinds()) {
    SCOPED_TRACE(k.name);
    LearnReport report;
    const auto model = k.learn(demos, settings_for(k), &report);
    ASSERT_TRUE(model);
    EXPECT_EQ(model->type(), k.type);
    const auto file = dir.path() / (k.name + ".json");
    save_motion_model(file, *model);
    const auto loaded = load_motion_model(file);
    EXPECT_EQ(loaded->to_json().at("kind"), k.name);
    VectorXd s = VectorXd::Constant(model->state_dim(), 2.5), a(model->output_dim()), b(model->output_dim());
    s(0) = -4;
    model->evaluate(s, a);
    loaded->evaluate(s, b);
    EXPECT_EQ(a, b);  // exactly: the file keeps every double
    if (k.learner != "lssvm") EXPECT_FALSE(report.chosen.empty());  // the kind's rule chose something
  }
}

TEST(Registry, FilesWithoutAKindLoadByLearnerAndType) {
  const Demonstrations demos = small_demos();
  for (const char* name : {"ds1", "stable-ds1", "gmr"}) {
    SCOPED_TRACE(name);
    const auto model = learn_model(name, demos, settings_for(model_kind(name)));
    nlohmann::json j = model->to_json();
    j.erase("kind");  // as written before the registry
    const auto loaded = motion_model_from_json(j, "old");
    VectorXd s = VectorXd::Constant(model->state_dim(), 1.0), a(model->output_dim()), b(model->output_dim());
    model->evaluate(s, a);
    loaded->evaluate(s, b);
    EXPECT_EQ(a, b);
  }
  nlohmann::json bad = learn_model("ds1", demos, settings_for(model_kind("ds1")))->to_json();
  bad["kind"] = "ds9";
  try {
    (void)motion_model_from_json(bad, "bad");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stable-ds1"), std::string::npos) << e.what();
  }
  bad["kind"] = "gmr";  // a kind that does not match the file's learner
  EXPECT_THROW((void)motion_model_from_json(bad, "bad"), InputError);
}
