#include "recognition_training.h"

#include <random>
#include <string>
#include <thread>

#include "affordflow/common/parallel.h"
#include "affordflow/sim/camera.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {

std::vector<PointCloud> render_training_views(const ToolModel& tool, size_t tool_index,
                                              const RecognizerTraining& training,
                                              const RecognitionParams& params) {
  std::vector<PointCloud> out;
  std::mt19937_64 gen(derive_seed(
      training.seed, "recognition-training/" + tool.name + "/" + std::to_string(tool_index)));
  std::uniform_real_distribution<double> phi(-180.0, 180.0);
  std::uniform_real_distribution<double> delta(training.delta_min_cm, training.delta_max_cm);
  std::uniform_int_distribution<int> view(0, 3);
  CameraConfig cfg;
  cfg.color = false;
  for (int k = 0; k < training.views; ++k) {
    const double a = phi(gen);
    const double b = delta(gen);
    const int v = view(gen);
    const uint64_t noise = gen();
    const View rendered = render_view(tool, Grasp{a, b}, v, noise, cfg);
    ViewCloud vc = view_to_cloud(rendered, params.pose.view);
    if (vc.error.empty()) out.push_back(std::move(vc.cloud));
  }
  return out;
}

std::unique_ptr<ToolRecognizer> make_recognizer(const std::vector<ToolModel>& tools,
                                                const RecognizerTraining& training,
                                                const RecognitionParams& params) {
  std::vector<KnownTool> known;
  known.reserve(tools.size());
  for (const ToolModel& t : tools) known.push_back({t.name, t.family, t.cloud});
  std::vector<std::vector<PointCloud>> views(tools.size());
  const int threads = training.threads > 0
                          ? training.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  parallel_for(tools.size(), threads,
               [&](size_t i) { views[i] = render_training_views(tools[i], i, training, params); });
  return std::make_unique<ToolRecognizer>(std::move(known), views, params);
}

}  // namespace affordflow::sim
