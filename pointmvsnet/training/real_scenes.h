// SPDX-License-Identifier: BSD-3-Clause
// Real photographs with ground-truth depth, in the layout of ../shared/data/{real-training-pairs,tum-rgbd-pairs}:
// one folder per two-view sample (images/*.jpg, gt_depth/*.png with an optional gt_depth/scale.txt, sparse/ as a
// COLMAP text model). Samples that contain an identical frame (same image bytes) come from one sequence and share
// its world frame, so they are merged into one multi-view scene: that is how the two-view sets give real
// multi-view training samples and the real multi-view validation of evaluate_network.
#pragma once

#include "evaluation/photometric_pose_refinement.h"
#include "pointmvsnet/training/trainer.h"
#include "view_selection/depth_range.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace mvs {

// How far a source's own ground truth may disagree with a reference point for the source to see it: two
// sensor maps (Kinect, Xtion, MVS) each carry about 1 % of noise.
constexpr double kRealSeenTolerance = 0.03;

// A frame's camera (at its image's size) with its image and ground-truth depth.
struct RealFrame : PinholeCamera {
  std::string sample;      // folder the frame was read from (the first, when several samples hold it)
  std::string image_path;  // colour image
  std::string depth_path;  // 16-bit PNG, depth = value * depth_scale, 0 = unknown
  double depth_scale = 0.001;
};

struct RealScene {
  std::string name;               // the sample folders, joined by '+'
  std::vector<RealFrame> frames;  // distinct frames, in sample then image-name order
};

struct RealSceneReadOptions {
  // Samples whose manifest.tsv `flag` column holds one of these are left out (the README of
  // real-training-pairs flags sun3d_006, whose ground-truth pose disagrees with its images).
  std::vector<std::string> skipped_flags = {"gt_inconsistent"};
  bool merge_shared_frames = true;  // false: one scene per sample folder
  int max_samples = -1;             // the first samples in name order (-1: all)
};

// Reads every sample folder under `root` (those with a sparse/ folder), merged into scenes. Throws naming the
// folder and the problem: a missing image or depth map, a model without two images, a shared frame whose
// poses disagree between its samples.
std::vector<RealScene> ReadRealScenes(const std::string& root, const RealSceneReadOptions& options = {});

// A frame's ground-truth depth (CV_32F, depth_scale applied, 0 = unknown) at its full size; throws naming the
// file when it is not a 16-bit PNG of the camera's size.
cv::Mat ReadRealFrameDepth(const RealFrame& frame);

struct RealSampleOptions {
  int max_image_size = 640;  // longest side the images are scaled down to (sides multiples of 8)
  int max_sources = 4;
  // A frame is a source when it sees at least this share of the reference's ground truth (kRealSeenTolerance).
  double min_source_overlap = 0.2;
  DepthRangeOptions range;  // ground-truth percentiles and stretch, as COLMAP bounds sparse depths
  // The loss only where a source sees the surface (as TrainingDataOptions::ground_truth_seen_only).
  bool ground_truth_seen_only = false;

  void Check() const;  // throws std::invalid_argument naming the field
};

// The frames of `scene` that can serve `reference` as sources, best overlap first, at most max_sources, with
// their overlaps; computed on the sample-sized ground truth.
struct RealSourceChoice {
  std::vector<int> frames;
  std::vector<double> overlaps;
};

// A training / evaluation sample: frame `reference` of `scene` with its sources (all frames are read from disk
// and scaled to max_image_size, intrinsics scaled with them), its ground truth and the sources' ground truth, a
// depth range from the reference's ground truth. An empty `sources` list in the result means no frame sees
// enough of the reference. `choice` (optional) receives the sources and overlaps.
TrainingSample LoadRealSample(const RealScene& scene, int reference, const RealSampleOptions& options,
                              RealSourceChoice* choice = nullptr);

// Registers every source pose of `sample` to the images through the reference's ground truth (Ceres,
// evaluation/photometric_pose_refinement.h): sensor ground truth registers its frames only to a few pixels, which
// at multi-view baselines is several per cent of depth, so that scores measure the registration instead of the
// stereo. The source depths stay as they are (only the poses move). Returns one result per source; throws
// std::invalid_argument naming `where` when a source cannot be registered.
std::vector<PhotometricPoseRefinementResult> RegisterSourcePoses(TrainingSample* sample, const std::string& where);

// Registers the frames of a multi-view scene to each other through their ground truth, so that a fused-cloud
// comparison measures the stereo and not the sensor's pose error (RegisterSourcePoses does it per sample, for
// per-pixel scores; a scene needs one pose per frame). Frame 0 keeps its pose. Then, largest overlap first, each
// frame is registered through the already registered frame whose ground truth it sees most (at least
// options.min_source_overlap), so every pose is chained to frame 0. Frames that see no registered frame keep
// their pose. Returns one entry per registered frame; throws std::invalid_argument naming the frame when Ceres
// finds too few textured pixels.
struct RealFrameRegistration {
  int frame = 0;    // registered
  int through = 0;  // the frame whose ground truth registered it
  double overlap = 0;
  PhotometricPoseRefinementResult result;
};
std::vector<RealFrameRegistration> RegisterSceneFrames(RealScene* scene, const RealSampleOptions& options);

// (scene, reference frame) of every frame of `scenes` that has at least one source under `options`, in scene
// order; scenes with fewer than `min_frames` frames are skipped (3: the multi-view validation).
struct RealViewRef {
  int scene = 0;
  int reference = 0;
};
std::vector<RealViewRef> ListRealViews(const std::vector<RealScene>& scenes, const RealSampleOptions& options,
                                       int min_frames = 2);
// `count` of `views` spread evenly over the list (every scene, not the first ones); all of them when count is
// negative or not smaller than the list.
std::vector<RealViewRef> SpreadViews(const std::vector<RealViewRef>& views, int count);

}  // namespace mvs
