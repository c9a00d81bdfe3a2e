// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/training_data.h"

#include "pointmvsnet/synthetic/random.h"
#include "pointmvsnet/synthetic/renderer.h"
#include "pointmvsnet/synthetic/scene_generator.h"
#include "view_selection/depth_range.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

// Random streams of one scene, apart from the generator's own.
enum Stream : uint64_t {
  kSceneLook = 101,
  kReference = 102,
  kLightingOfSample = 103,
  kRingDensity = 104,
  kRangeStretch = 105
};

InputView ToInputView(const SceneCamera& pixel_centre_camera, const cv::Mat& image) {
  return InputView{pixel_centre_camera, image};
}

double ValidFraction(const cv::Mat& depth) {
  return static_cast<double>(cv::countNonZero(depth > 0)) / static_cast<double>(depth.total());
}

}  // namespace

DataSplit DataSplitFromName(const std::string& name) {
  if (name == "train") return DataSplit::kTrain;
  if (name == "validation") return DataSplit::kValidation;
  if (name == "test") return DataSplit::kTest;
  throw std::invalid_argument("unknown data split '" + name + "' (train | validation | test)");
}

std::string DataSplitName(DataSplit split) {
  switch (split) {
    case DataSplit::kTrain:
      return "train";
    case DataSplit::kValidation:
      return "validation";
    case DataSplit::kTest:
      return "test";
  }
  return "?";
}

void TrainingDataOptions::Check() const {
  auto fail = [](const std::string& message) { throw std::invalid_argument("TrainingDataOptions: " + message); };
  if (width < 16 || height < 16) fail("width and height must be >= 16");
  if (num_views < 2) fail("num_views must be >= 2 (a reference and a source)");
  if (min_num_views != 0 && (min_num_views < 2 || min_num_views > num_views))
    fail("min_num_views must be 0 (= num_views) or in [2, num_views]");
  if (samples_per_scene < 1) fail("samples_per_scene must be >= 1");
  if (ring_views < num_views || path_views < num_views) fail("ring_views and path_views must be >= num_views");
  if (min_ring_views != 0 && (min_ring_views < num_views || min_ring_views > ring_views))
    fail("min_ring_views must be 0 (= ring_views) or in [num_views, ring_views]");
  const DepthRangeOptions colmap;
  if (max_far_stretch < colmap.max_stretch) fail("max_far_stretch must be >= 1.25 (COLMAP's stretch)");
  if (min_near_stretch <= 0 || min_near_stretch > colmap.min_stretch) fail("min_near_stretch must be in (0, 0.75]");
  if (num_lightings < 1) fail("num_lightings must be >= 1");
  if (max_specular < 0 || max_noise_sigma < 0 || max_blur_sigma < 0) fail("specular, noise and blur must be >= 0");
  if (exposure_variation < 0 || exposure_variation >= 1) fail("exposure_variation must be in [0, 1)");
  if (supersampling < 1) fail("supersampling must be >= 1");
  if (num_textures < 1) fail("num_textures must be >= 1");
  if (!(min_valid_fraction >= 0 && min_valid_fraction <= 1)) fail("min_valid_fraction must be in [0, 1]");
  if (score_stride < 1) fail("score_stride must be >= 1");
  const std::vector<std::string> known = SceneKinds();
  for (const std::string& kind : kinds)
    if (std::find(known.begin(), known.end(), kind) == known.end()) fail("unknown scene kind '" + kind + "'");
  view_score.Check();
}

bool TrainingDataOptions::StretchesDepthRange() const {
  const DepthRangeOptions colmap;
  return max_far_stretch > colmap.max_stretch || min_near_stretch < colmap.min_stretch;
}

std::string TrainingDataOptions::DepthRangeStretchText() const {
  const DepthRangeOptions colmap;
  std::ostringstream out;
  out << "x";
  if (StretchesDepthRange()) out << min_near_stretch << "-";
  out << colmap.min_stretch << " / x" << colmap.max_stretch;
  if (StretchesDepthRange()) out << "-" << max_far_stretch;
  return out.str();
}

DepthRangeOptions TrainingDataOptions::DrawDepthRange(Random* random) const {
  DepthRangeOptions range;
  if (!StretchesDepthRange()) return range;
  range.max_stretch *= std::exp(random->Uniform(0.0, std::log(max_far_stretch / range.max_stretch)));
  range.min_stretch = random->Uniform(min_near_stretch, range.min_stretch);
  return range;
}

uint64_t SceneSeed(DataSplit split, uint64_t base_seed, int64_t index) {
  if (base_seed >= (uint64_t{1} << 24)) throw std::invalid_argument("SceneSeed: base seed must be < 2^24");
  if (index < 0 || index >= (int64_t{1} << 32)) throw std::invalid_argument("SceneSeed: index out of range");
  return (static_cast<uint64_t>(split) + 1) << 60 | base_seed << 32 | static_cast<uint64_t>(index);
}

SceneCamera PixelCentreCamera(const SceneCamera& camera) {
  SceneCamera shifted = camera;
  shifted.K(0, 2) -= 0.5;
  shifted.K(1, 2) -= 0.5;
  return shifted;
}

double GeometricViewScore(const SceneCamera& reference, const cv::Mat& reference_depth, const SceneCamera& candidate,
                          const cv::Mat& candidate_depth, int stride, const ViewScoreOptions& options) {
  const Eigen::Matrix3d K_inv = reference.K.inverse();
  const Eigen::Matrix3d K_candidate = candidate.K;
  const Eigen::Vector3d reference_center = reference.Center(), candidate_center = candidate.Center();
  double score = 0;
  for (int r = stride / 2; r < reference_depth.rows; r += stride) {
    for (int c = stride / 2; c < reference_depth.cols; c += stride) {
      const float depth = reference_depth.at<float>(r, c);
      if (!(depth > 0)) continue;
      const Eigen::Vector3d point =
          reference.R.transpose() * (depth * (K_inv * Eigen::Vector3d(c, r, 1.0)) - reference.t);
      const Eigen::Vector3d in_candidate = candidate.R * point + candidate.t;
      if (!(in_candidate.z() > 0)) continue;
      const Eigen::Vector3d projected = K_candidate * in_candidate;
      const int u = static_cast<int>(std::lround(projected.x() / projected.z()));
      const int v = static_cast<int>(std::lround(projected.y() / projected.z()));
      if (u < 0 || v < 0 || u >= candidate_depth.cols || v >= candidate_depth.rows) continue;
      const float seen = candidate_depth.at<float>(v, u);
      const bool occluded = std::abs(seen - in_candidate.z()) > kRenderedSeenTolerance * in_candidate.z();
      if (!(seen > 0) || occluded) continue;
      const Eigen::Vector3d a = (reference_center - point).normalized(), b = (candidate_center - point).normalized();
      const double theta = std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
      score += TriangulationAngleWeight(theta, options);
    }
  }
  return score;
}

TrainingSampleGenerator::TrainingSampleGenerator(const TrainingDataOptions& options, DataSplit split,
                                                 uint64_t base_seed, std::shared_ptr<const TextureLibrary> library)
    : options_(options), split_(split), base_seed_(base_seed), library_(std::move(library)) {
  options_.Check();
  if (options_.kinds.empty()) options_.kinds = SceneKinds();
  SceneSeed(split, base_seed, 0);  // validates the seed
  if (!library_) library_ = std::make_shared<TextureLibrary>(TextureDirsFromList(options_.texture_dirs));
}

const TrainingSampleGenerator::CachedScene& TrainingSampleGenerator::SceneAt(int64_t scene_index) {
  if (cached_.index == scene_index) return cached_;
  SceneOptions scene;
  scene.kind = options_.kinds[scene_index % options_.kinds.size()];
  scene.seed = SceneSeed(split_, base_seed_, scene_index);
  scene.num_views = scene.kind == "object_ring" ? options_.ring_views : options_.path_views;
  if (scene.kind == "object_ring" && options_.min_ring_views > 0 && options_.min_ring_views < options_.ring_views) {
    Random density(MixSeed(scene.seed, kRingDensity));  // its own stream: the other draws stay as they were
    scene.num_views = density.UniformInt(options_.min_ring_views, options_.ring_views);
  }
  scene.width = options_.width;
  scene.height = options_.height;
  scene.supersampling = options_.supersampling;
  scene.texture_split = split_ == DataSplit::kTrain        ? "train"
                        : split_ == DataSplit::kValidation ? "validation"
                                                           : "test";
  scene.texture_dirs = options_.texture_dirs;
  scene.num_textures = options_.num_textures;
  scene.exposure_variation = options_.exposure_variation;
  // Per-scene look: field of view, shininess, sensor noise and focus vary so that no single look dominates.
  Random look(MixSeed(scene.seed, kSceneLook));
  scene.fov_deg = look.Uniform(45.0, 65.0);
  scene.specular = look.Bernoulli(0.4) ? look.Uniform(0.0, options_.max_specular) : 0.0;
  scene.noise_sigma = look.Uniform(0.0, options_.max_noise_sigma);
  scene.blur_sigma = look.Bernoulli(0.3) ? look.Uniform(0.0, options_.max_blur_sigma) : 0.0;
  scene.Check();

  cached_ = CachedScene();
  cached_.scene = GenerateScene(scene, *library_);
  RenderOptions depth_only = RenderOptions::FromScene(scene);
  depth_only.render_image = false;
  for (const SceneCamera& camera : cached_.scene.cameras)
    cached_.depths.push_back(RenderView(cached_.scene, PixelCentreCamera(camera), depth_only).depth);
  cached_.index = scene_index;
  return cached_;
}

TrainingSampleGenerator::ReferenceDraw TrainingSampleGenerator::DrawReference(
    int64_t index, const std::vector<std::pair<uint64_t, int>>& taken) {
  // A scene without a usable reference (rare: a path looking past everything) is replaced by another scene of
  // the same kind (when the number of kinds divides 2^28), deterministically: scene index + k * 2^28.
  const int64_t first_scene = index / options_.samples_per_scene;
  ReferenceDraw draw;
  for (int64_t replacement = 0; replacement < 8 && draw.reference < 0; ++replacement) {
    const CachedScene& cached = SceneAt(first_scene + (replacement << 28));
    draw.scene = &cached;
    const Scene& scene = cached.scene;
    const int num_cameras = static_cast<int>(scene.cameras.size());
    Random random(
        MixSeed(scene.options.seed, kReference + 16 * static_cast<uint64_t>(index % options_.samples_per_scene)));
    // Draw references until one has enough ground truth and enough overlapping sources.
    for (int attempt = 0; attempt < 4 * num_cameras && draw.reference < 0; ++attempt) {
      const int candidate = random.UniformInt(0, num_cameras - 1);
      // Taken by an earlier sample of this scene: draw again (the scene's samples are distinct views; a draw
      // that is not taken stays what it was, so the sequences without repeats are unchanged).
      if (std::find(taken.begin(), taken.end(), std::make_pair(scene.options.seed, candidate)) != taken.end()) continue;
      if (ValidFraction(cached.depths[candidate]) < options_.min_valid_fraction) continue;
      draw.ranked.clear();
      const SceneCamera ref_camera = PixelCentreCamera(scene.cameras[candidate]);
      for (int j = 0; j < num_cameras; ++j) {
        if (j == candidate) continue;
        const double score =
            GeometricViewScore(ref_camera, cached.depths[candidate], PixelCentreCamera(scene.cameras[j]),
                               cached.depths[j], options_.score_stride, options_.view_score);
        if (score > 0) draw.ranked.emplace_back(score, j);
      }
      if (static_cast<int>(draw.ranked.size()) < options_.num_views - 1) continue;
      std::sort(draw.ranked.begin(), draw.ranked.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
      draw.reference = candidate;
    }
    draw.stream = random;
  }
  if (draw.reference < 0)
    throw std::runtime_error("TrainingSampleGenerator: sample " + std::to_string(index) +
                             ": no scene with a view with enough ground truth and overlapping sources");
  return draw;
}

TrainingSample TrainingSampleGenerator::Sample(int64_t index, SampleInfo* info) {
  if (index < 0) throw std::invalid_argument("TrainingSampleGenerator::Sample: negative index");
  // The references of this scene's earlier samples (functions of their index): kept from the draws so far, the
  // missing ones replayed, so that sequential access draws each reference once.
  const int64_t scene_block = index / options_.samples_per_scene;
  const size_t position = static_cast<size_t>(index % options_.samples_per_scene);
  if (references_block_ != scene_block) {
    references_block_ = scene_block;
    references_.clear();
  }
  while (references_.size() < position) {
    const int64_t earlier_index = scene_block * options_.samples_per_scene + static_cast<int64_t>(references_.size());
    const ReferenceDraw earlier = DrawReference(earlier_index, references_);
    references_.emplace_back(earlier.scene->scene.options.seed, earlier.reference);
  }
  const std::vector<std::pair<uint64_t, int>> taken(references_.begin(), references_.begin() + position);
  ReferenceDraw draw = DrawReference(index, taken);
  if (references_.size() == position) references_.emplace_back(draw.scene->scene.options.seed, draw.reference);
  // SceneAt keeps one scene: the last draw's, which is this sample's.
  const CachedScene& cached = *draw.scene;
  const Scene& scene = cached.scene;
  const int reference = draw.reference;
  const std::vector<std::pair<double, int>>& ranked = draw.ranked;
  Random& random = draw.stream;  // the reference stream, continued for the view count and the lighting
  // Drawn only when the count varies, so that fixed-count sequences stay what they were.
  const int num_views = options_.min_num_views > 0 && options_.min_num_views < options_.num_views
                            ? random.UniformInt(options_.min_num_views, options_.num_views)
                            : options_.num_views;
  const int num_sources = num_views - 1;

  // Object rings are seen under several lightings, like DTU's seven; each sample picks one for all its views.
  Scene lit = scene;
  if (scene.options.kind == "object_ring" && options_.num_lightings > 1) {
    Random light(MixSeed(scene.options.seed, kLightingOfSample));
    std::vector<Lighting> lightings;
    for (int l = 0; l < options_.num_lightings; ++l) {
      const double azimuth = light.Uniform(0, 2 * M_PI), elevation = light.Uniform(0.35, 1.35);
      Lighting lighting = scene.lighting;
      lighting.direction = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const float ambient = static_cast<float>(light.Uniform(0.25, 0.55));
      lighting.ambient = Eigen::Vector3f::Constant(ambient);
      lighting.diffuse = Eigen::Vector3f::Constant(static_cast<float>(light.Uniform(0.45, 0.9)));
      lightings.push_back(lighting);
    }
    lit.lighting = lightings[random.UniformInt(0, options_.num_lightings - 1)];
  }

  RenderOptions image_only = RenderOptions::FromScene(scene.options);
  image_only.render_depth = false;
  auto view_of = [&](int camera) {
    const cv::Mat image = RenderView(lit, scene.cameras[camera], image_only).image;
    return ToInputView(PixelCentreCamera(scene.cameras[camera]), image);
  };

  TrainingSample sample;
  sample.reference = view_of(reference);
  for (int s = 0; s < num_sources; ++s) sample.sources.push_back(view_of(ranked[s].second));
  sample.depth = cached.depths[reference].clone();
  for (int s = 0; s < num_sources; ++s) sample.source_depths.push_back(cached.depths[ranked[s].second].clone());
  std::vector<double> depths;
  depths.reserve(sample.depth.total());
  for (int r = 0; r < sample.depth.rows; ++r)
    for (int c = 0; c < sample.depth.cols; ++c) depths.push_back(sample.depth.at<float>(r, c));
  // Its own stream per sample, so that the other draws stay as they were.
  Random stretch(MixSeed(scene.options.seed, kRangeStretch + 16 * static_cast<uint64_t>(index)));
  const DepthRangeOptions range_options = options_.DrawDepthRange(&stretch);
  const DepthRange range = DepthRangeFromDepths(std::move(depths), scene.cameras[reference].name, range_options);
  sample.depth_min = range.min;
  sample.depth_max = range.max;
  if (options_.ground_truth_seen_only) {
    std::vector<DepthView> sources;
    for (int s = 0; s < num_sources; ++s) sources.push_back(ToDepthView(sample.sources[s], sample.source_depths[s]));
    sample.depth = MaskedDepth(
        sample.depth, SeenBySources(ToDepthView(sample.reference, sample.depth), sources, kRenderedSeenTolerance));
  }

  if (info != nullptr) {
    info->kind = scene.options.kind;
    info->scene_seed = scene.options.seed;
    info->reference = reference;
    info->num_cameras = static_cast<int>(scene.cameras.size());
    info->sources.clear();
    info->source_scores.clear();
    for (int s = 0; s < num_sources; ++s) {
      info->sources.push_back(ranked[s].second);
      info->source_scores.push_back(ranked[s].first);
    }
    info->texture_names.clear();
    for (const auto& texture : scene.textures) info->texture_names.push_back(texture->name);
    info->valid_fraction = ValidFraction(sample.depth);
  }
  return sample;
}

}  // namespace mvs
