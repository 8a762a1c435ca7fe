#pragma once
// The data of the browser viewer (`lspbd view`, --view): a run's scenes as JSON, and the one self-contained
// HTML page that embeds them with the viewer's script (viewer/, bundled by the build). Every position is in
// the task frame and the task's units; the arm is placed by the inverse of the goal frame's pose X_BG.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "lspbd/io/io.hpp"
#include "lspbd/perception/camera_feed.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd {

//! Where the arm of a simulation comes from.
struct ViewArm {
  std::filesystem::path urdf;  //!< the URDF the run used (its meshes, if any, are inlined)
  double unit = 0.001;         //!< metres per task unit (task files are in mm)
};

//! A scene of the task alone: goal, obstacles (with their velocities), workspace box, starts and, when the
//! file is there, the recorded demonstrations.
[[nodiscard]] nlohmann::json task_scene(const Task& task);

//! Demonstrations as the viewer's series ({"name", "t", "p"} each).
[[nodiscard]] nlohmann::json demonstrations_json(const Demonstrations& demos);

//! The scene of an experiment: the task's, the demonstrations the models learned from (when given) instead of
//! the task file's, and each configuration's trajectory table (name, table) as a group of reproductions.
[[nodiscard]] nlohmann::json experiment_scene(const Task& task, const Demonstrations* training,
                                              const std::vector<std::pair<std::string, NamedMatrix>>& trajectories);

//! Adds the reproductions of a trajectory table (start,t,<names>,...: reproduce's -o, experiment's
//! trajectories/) to `scene`, one per start (at most 2000 points each, thinned evenly), labelled `group`.
void add_trajectory_table(nlohmann::json& scene, const NamedMatrix& table, const std::vector<std::string>& names,
                          const std::string& group);

//! Adds a simulation log (sim.csv: t, q1..qn, ref_*, tool_*, contact) to `scene`: the arm animated by the
//! joint angles (joints named as `joint_names`, the URDF's movable joints in order), the reference and the
//! measured tool path, and one contact event per stretch of contact (its first time, where the tool was,
//! the peak force).
void add_simulation_log(nlohmann::json& scene, const NamedMatrix& log, const std::vector<std::string>& joint_names,
                        const Task& task, const ViewArm& arm);
//! Adds the intruder of a simulation log as it went (sim.csv's intruder_x, _y, _z: where its body was, which
//! for a body region that yields is not its planned path): a sphere of `radius` (task units) moved with the
//! time. Nothing when the log has no such columns (no intruder, or a log before them).
void add_intruder_log(nlohmann::json& scene, const NamedMatrix& log, double radius);
//! Adds what the task's depth cameras perceived (scene key `perception`: the cameras, the voxel edge, and per
//! frame its times, perceived boxes with their velocities and occupied voxels' centres), for the viewer to
//! draw beside the true obstacles. Nothing without records.
void add_perception_log(nlohmann::json& scene, const Task& task,
                        const std::vector<perception::PerceptionRecord>& records);

//! The view of a run folder: `lspbd simulate`'s (sim.csv, metrics.json), `lspbd experiment`'s (results.json,
//! training_demos.csv, trajectories/) or `lspbd lasa`'s (rollouts/, one 2-D scene per shape). The task file
//! is the one the run names unless `task_file` is given; `urdf` is the arm of a simulation. Throws InputError
//! naming the folder when it holds none of them.
[[nodiscard]] nlohmann::json view_of_folder(const std::filesystem::path& dir, const std::filesystem::path& urdf,
                                            const std::optional<std::filesystem::path>& task_file = std::nullopt);

//! A view document ({"format": "lspbd-view", "scenes": [...]}) of scenes.
[[nodiscard]] nlohmann::json view_document(nlohmann::json scenes);

//! The page: `bundle` (the viewer's script) and `document` inlined into one HTML file that needs no network.
[[nodiscard]] std::string view_html(const nlohmann::json& document, std::string_view bundle, const std::string& title);

}  // namespace lspbd
