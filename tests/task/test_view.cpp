// The viewer's data (lspbd/task/view.hpp): the page's script and data cannot close their elements, a
// trajectory table becomes one series per start, a simulation log's contacts become events, and the arm's
// base is the inverse of the goal frame's pose.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "lspbd/core/error.hpp"
#include "lspbd/task/view.hpp"

namespace lspbd {
namespace {

TEST(View, PageKeepsScriptAndDataInsideTheirElements) {
  const nlohmann::json doc = view_document(nlohmann::json::array({{{"title", "a</script><b>"}}}));
  const std::string html = view_html(doc, "var s = \"</script>\"; var t = a</b;", "x < y");
  // One closing tag per element (data, script), one for the title.
  size_t closes = 0;
  for (size_t at = html.find("</script>"); at != std::string::npos; at = html.find("</script>", at + 1)) ++closes;
  EXPECT_EQ(closes, 2u);
  EXPECT_NE(html.find("var s = \"<\\/script>\""), std::string::npos);  // the same string in JS
  EXPECT_NE(html.find("a</b;"), std::string::npos);                     // other code untouched
  EXPECT_NE(html.find("<title>x &lt; y</title>"), std::string::npos);
  // The data parses back to the document.
  const std::string open = "<script id=\"lspbd-data\" type=\"application/json\">";
  const size_t a = html.find(open) + open.size();
  EXPECT_EQ(nlohmann::json::parse(html.substr(a, html.find("</script>", a) - a)), doc);
}

TEST(View, TrajectoryTableIsOneSeriesPerStartThinnedTo2000Points) {
  NamedMatrix t{{"start", "t", "x", "y"}, Eigen::MatrixXd(3 + 5001, 4)};
  for (int i = 0; i < 3; ++i) t.values.row(i) << 0, 0.1 * i, i, -i;
  for (int i = 0; i < 5001; ++i) t.values.row(3 + i) << 1, 0.01 * i, 2.0 * i, 1;
  nlohmann::json scene = nlohmann::json::object();
  add_trajectory_table(scene, t, {"x", "y"}, "ds2");
  ASSERT_EQ(scene["reproductions"].size(), 2u);
  const auto& r0 = scene["reproductions"][0];
  EXPECT_EQ(r0["group"], "ds2");
  EXPECT_EQ(r0["p"], nlohmann::json::parse("[[0,0],[1,-1],[2,-2]]"));
  EXPECT_EQ(r0["t"], nlohmann::json::parse("[0,0.1,0.2]"));
  const auto& r1 = scene["reproductions"][1];
  EXPECT_LE(r1["p"].size(), 2001u);
  EXPECT_EQ(r1["p"].size(), r1["t"].size());
  EXPECT_EQ(r1["p"].back(), nlohmann::json::parse("[10000,1]"));  // the end kept
  EXPECT_DOUBLE_EQ(r1["t"].back().get<double>(), 50.0);
  EXPECT_THROW(add_trajectory_table(scene, t, {"x", "z"}, "ds2"), InputError);
}

TEST(View, SimulationLogGivesTheArmContactsAndTheBase) {
  Task task;
  task.X_BG = Eigen::Translation3d(100, -200, 300) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  std::vector<std::string> names = {"t", "q1", "q2", "ref_x", "ref_y", "ref_z", "tool_x", "tool_y", "tool_z", "contact"};
  NamedMatrix log{names, Eigen::MatrixXd::Zero(6, 10)};
  const double contact[6] = {0, 2, 5, 0, 0, 1};
  for (int i = 0; i < 6; ++i) {
    log.values(i, 0) = 0.01 * i;
    log.values(i, 1) = 0.1 * i, log.values(i, 2) = -0.1 * i;
    log.values(i, 6) = i;  // tool_x
    log.values(i, 9) = contact[i];
  }
  nlohmann::json scene{{"reproductions", nlohmann::json::array()}};
  add_simulation_log(scene, log, {"j1", "j2"}, task, ViewArm{LSPBD_MODELS_DIR_FOR_TESTS "/iiwa14.urdf"});
  // Two stretches of contact: rows 1-2 (peak 5 N) and row 5.
  ASSERT_EQ(scene["contacts"].size(), 2u);
  EXPECT_DOUBLE_EQ(scene["contacts"][0]["t"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(scene["contacts"][0]["force"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(scene["contacts"][0]["p"][0].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(scene["contacts"][1]["t"].get<double>(), 0.05);
  const auto& arm = scene["arm"];
  EXPECT_EQ(arm["joints"], nlohmann::json::parse(R"(["j1","j2"])"));
  EXPECT_EQ(arm["q"][3], nlohmann::json::parse("[0.30000000000000004,-0.30000000000000004]"));
  EXPECT_DOUBLE_EQ(arm["scale"].get<double>(), 1000.0);
  Eigen::Matrix4d base;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) base(r, c) = arm["base"][4 * c + r];
  EXPECT_TRUE((base * task.X_BG.matrix()).isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  EXPECT_NE(arm["urdf"].get<std::string>().find("<robot name=\"iiwa14\">"), std::string::npos);
  EXPECT_EQ(scene["reproductions"].size(), 2u);  // the reference and the measured tool
}

}  // namespace
}  // namespace lspbd
