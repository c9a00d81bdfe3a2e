// SPDX-License-Identifier: BSD-3-Clause
// Training samples rendered in memory from synthetic scenes (mvs_synthetic): a reference view, source views
// picked by MVSNet's view score computed from the scene's geometry, exact ground-truth depth and a depth range
// from the ground truth's percentiles widened as COLMAP widens its sparse ranges.
//
// Splits are disjoint by scene seed and by photo: training scenes use the training photos, validation and
// test scenes the held-out photos of their split and seeds no training scene has.
//
// Pixel convention of the samples: network pixel (c, r) is the centre of image pixel (c, r), i.e. the
// renderer's image coordinate (c + 0.5, r + 0.5). The intrinsics of every InputView carry that half-pixel
// shift and the ground-truth depth is rendered with it, so image, cameras and depth agree exactly.
#pragma once

#include "evaluation/covisibility.h"
#include "pointmvsnet/synthetic/random.h"
#include "pointmvsnet/synthetic/scene.h"
#include "pointmvsnet/synthetic/texture_library.h"
#include "pointmvsnet/training/trainer.h"
#include "view_selection/depth_range.h"
#include "view_selection/view_score.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mvs {

// How far a source's rendered depth may disagree with a reference surface point for the source to see it (the
// view score's occlusion test and TrainingDataOptions::ground_truth_seen_only): rendered depth is exact.
constexpr double kRenderedSeenTolerance = 0.01;

enum class DataSplit { kTrain, kValidation, kTest };

DataSplit DataSplitFromName(const std::string& name);  // train | validation | test
std::string DataSplitName(DataSplit split);

struct TrainingDataOptions {
  int width = 160;  // sample image size (multiples of 8 keep the network's grid exact)
  int height = 128;
  int num_views = 3;  // reference + sources
  // When > 0: each sample has between min_num_views and num_views views (drawn per sample), so that the network
  // learns the variance cost of as many sources as the stereo command gives it (4 by default).
  int min_num_views = 0;
  int samples_per_scene = 6;       // references drawn from one scene before the next scene is generated
  std::vector<std::string> kinds;  // scene kinds in rotation; empty = SceneKinds()
  int ring_views = 49;             // object_ring cameras (DTU's 49 positions)
  // When > 0: each ring scene has between min_ring_views and ring_views cameras, so that sources are also as far
  // apart as in the sparse rings users shoot (20 views around an object: 18 degrees between neighbours).
  int min_ring_views = 0;
  int path_views = 24;  // cameras of room / facade / terrain paths
  // When > 1.25: each sample's far depth bound is stretched by a factor drawn log-uniformly in [1.25, max]
  // instead of COLMAP's fixed 1.25, and the near bound by one drawn in [min_near_stretch, 0.75]. Sparse
  // ranges are that loose: a few badly triangulated two-view points put the 99th percentile of a view's
  // sparse depths far behind its surface (2.8x the ground truth's on the demo ring).
  double max_far_stretch = 1.25;
  double min_near_stretch = 0.75;
  // Ground truth only where a chosen source sees the surface (evaluation/covisibility.h, 1 %): the pixels
  // no source sees carry no matching signal, only a guess from context. The depth range still comes from all
  // of the reference's ground truth.
  bool ground_truth_seen_only = false;
  int num_lightings = 7;         // object_ring: lightings a reference is rendered under (DTU has 7)
  double max_specular = 0.6;     // per-scene specular strength drawn in [0, max] for some scenes
  double max_noise_sigma = 3.0;  // per-scene image noise (8-bit units) drawn in [0, max]
  double max_blur_sigma = 0.8;   // per-scene blur drawn in [0, max] for some scenes
  double exposure_variation = 0.2;
  int supersampling = 2;
  int num_textures = 8;
  std::string texture_dirs;         // comma-separated; empty = the Debian packages' folders
  double min_valid_fraction = 0.5;  // references with less ground truth are skipped
  int score_stride = 4;             // pixels between the surface points that score a view pair
  ViewScoreOptions view_score;

  void Check() const;  // throws std::invalid_argument naming the field
  // True when the depth range is stretched per sample beyond COLMAP's fixed x0.75 / x1.25.
  bool StretchesDepthRange() const;
  // The stretch factors as the logs and tables print them: "x0.75 / x1.25", or "x0.6-0.75 / x1.25-3".
  std::string DepthRangeStretchText() const;
  // COLMAP's range options with this sample's stretch: far x a draw log-uniform in [1.25, max_far_stretch], then
  // near x a draw in [min_near_stretch, 0.75] (COLMAP's fixed x0.75 / x1.25 when nothing is stretched: no draw).
  DepthRangeOptions DrawDepthRange(Random* random) const;
};

// A view's camera with a depth map, for the covisibility test (evaluation/covisibility.h).
inline DepthView ToDepthView(const InputView& view, const cv::Mat& depth) { return DepthView{view, depth}; }

// Seed of scene `index` of a split: the split and the base seed occupy the high bits, so no two splits
// (and no two base seeds below 2^24) share a scene.
uint64_t SceneSeed(DataSplit split, uint64_t base_seed, int64_t index);

// What a sample was made of (for logs and tests).
struct SampleInfo {
  std::string kind;
  uint64_t scene_seed = 0;
  int reference = 0;
  int num_cameras = 0;       // of the scene
  std::vector<int> sources;  // camera indices, best score first
  std::vector<double> source_scores;
  std::vector<std::string> texture_names;
  double valid_fraction = 0;  // pixels of the reference with ground truth
};

// MVSNet's pair score from geometry: surface points of the reference's ground-truth depth (every `stride`
// pixels) that `candidate` sees (in its image and not occluded: its own depth agrees within 1 %), each
// weighted by G(triangulation angle). `depths` are depth maps of the cameras rendered with `cameras`.
double GeometricViewScore(const SceneCamera& reference, const cv::Mat& reference_depth, const SceneCamera& candidate,
                          const cv::Mat& candidate_depth, int stride, const ViewScoreOptions& options = {});

// The camera whose integer pixel coordinates are the centres of `camera`'s pixels (cx, cy shifted by -0.5).
SceneCamera PixelCentreCamera(const SceneCamera& camera);

class TrainingSampleGenerator {
 public:
  // `library` may be shared between generators (photos are decoded once); nullptr opens options.texture_dirs.
  TrainingSampleGenerator(const TrainingDataOptions& options, DataSplit split, uint64_t base_seed,
                          std::shared_ptr<const TextureLibrary> library = nullptr);

  // Sample `index` of this split's sequence; the same options, split, seed and index give the same sample.
  // Consecutive indices share a scene (samples_per_scene), so sequential access renders each scene once.
  TrainingSample Sample(int64_t index, SampleInfo* info = nullptr);

  const TrainingDataOptions& options() const { return options_; }
  DataSplit split() const { return split_; }

 private:
  struct CachedScene {
    int64_t index = -1;
    Scene scene;
    std::vector<cv::Mat> depths;  // every camera, pixel-centre convention
  };
  const CachedScene& SceneAt(int64_t scene_index);
  struct ReferenceDraw {
    int reference = -1;
    std::vector<std::pair<double, int>> ranked;  // (score, camera) of the candidate sources, best first
    const CachedScene* scene = nullptr;
    Random stream{0};  // the reference draw's stream, continued by the sample
  };
  // The reference of sample `index` and its ranked sources; `taken` holds (scene seed, camera) pairs that
  // earlier samples of the same scene use.
  ReferenceDraw DrawReference(int64_t index, const std::vector<std::pair<uint64_t, int>>& taken);

  TrainingDataOptions options_;
  DataSplit split_;
  uint64_t base_seed_;
  std::shared_ptr<const TextureLibrary> library_;
  CachedScene cached_;
  // (scene seed, reference) of the samples of scene block references_block_ drawn so far, in sample order.
  int64_t references_block_ = -1;
  std::vector<std::pair<uint64_t, int>> references_;
};

}  // namespace mvs
