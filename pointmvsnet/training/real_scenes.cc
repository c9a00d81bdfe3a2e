// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/real_scenes.h"

#include "colmap_plugin/formats/sparse_model.h"
#include "colmap_plugin/formats/workspace.h"
#include "evaluation/covisibility.h"
#include "pointmvsnet/synthetic/random.h"
#include "pointmvsnet/training/training_data.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

// manifest.tsv: name -> flag, when the file and both columns exist.
std::map<std::string, std::string> ManifestFlags(const std::string& root) {
  std::map<std::string, std::string> flags;
  std::ifstream in(root + "/manifest.tsv");
  if (!in) return flags;
  std::string line;
  if (!std::getline(in, line)) return flags;
  auto split = [](const std::string& text) {
    std::vector<std::string> fields;
    std::stringstream stream(text);
    std::string field;
    while (std::getline(stream, field, '\t')) fields.push_back(field);
    return fields;
  };
  const std::vector<std::string> header = split(line);
  const auto name_column = std::find(header.begin(), header.end(), "name");
  const auto flag_column = std::find(header.begin(), header.end(), "flag");
  if (name_column == header.end() || flag_column == header.end()) return flags;
  const size_t name_index = name_column - header.begin(), flag_index = flag_column - header.begin();
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split(line);
    if (fields.size() > std::max(name_index, flag_index)) flags[fields[name_index]] = fields[flag_index];
  }
  return flags;
}

double DepthScale(const std::string& sample_dir) {
  const std::string path = sample_dir + "/gt_depth/scale.txt";
  if (!std::filesystem::exists(path)) return 0.001;  // tum-rgbd-pairs: millimetres
  std::ifstream in(path);
  double scale = 0;
  if (!(in >> scale) || !(scale > 0)) throw std::runtime_error(path + ": expected one positive number");
  return scale;
}

// The sample size of a W x H image: scaled down to max_image_size, sides rounded to multiples of 8 (as the
// network's NetworkImageSize does, so that the network does not resize again).
cv::Size SampleSize(int width, int height, int max_image_size) {
  double scale = 1.0;
  if (max_image_size > 0 && std::max(width, height) > max_image_size)
    scale = static_cast<double>(max_image_size) / std::max(width, height);
  auto round8 = [](double side) { return std::max(8, static_cast<int>(std::lround(side / 8)) * 8); };
  return cv::Size(round8(width * scale), round8(height * scale));
}

// A frame's depth at the sample size, nearest (pixel (c, r) of a w x h map is image coordinate (c W / w, r H / h)).
cv::Mat SampleDepth(const RealFrame& frame, const cv::Size& size) {
  const cv::Mat full = ReadRealFrameDepth(frame);
  if (full.size() == size) return full;
  return ResizeNearestMap(full, size);
}

DepthView FrameDepthView(const RealFrame& frame, const cv::Size& size, const cv::Mat& depth) {
  return DepthView{frame.ScaledTo(size.width, size.height), depth};
}

// Sources of `reference` by overlap (share of its ground truth a frame sees), given every frame's sample depth.
RealSourceChoice ChooseSources(const RealScene& scene, int reference, const std::vector<cv::Mat>& depths,
                               const cv::Size& size, const RealSampleOptions& options) {
  const DepthView reference_view = FrameDepthView(scene.frames[reference], size, depths[reference]);
  const int valid = cv::countNonZero(depths[reference] > 0);
  std::vector<std::pair<double, int>> ranked;
  for (size_t j = 0; j < scene.frames.size(); ++j) {
    if (static_cast<int>(j) == reference || valid == 0) continue;
    const cv::Mat seen =
        SeenBySources(reference_view, {FrameDepthView(scene.frames[j], size, depths[j])}, kRealSeenTolerance);
    const double overlap = static_cast<double>(cv::countNonZero(seen)) / valid;
    if (overlap >= options.min_source_overlap) ranked.emplace_back(overlap, static_cast<int>(j));
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (static_cast<int>(ranked.size()) > options.max_sources) ranked.resize(options.max_sources);
  RealSourceChoice choice;
  for (const auto& [overlap, frame] : ranked) {
    choice.frames.push_back(frame);
    choice.overlaps.push_back(overlap);
  }
  return choice;
}

cv::Size SceneSampleSize(const RealScene& scene, const RealSampleOptions& options) {
  return SampleSize(scene.frames.at(0).width, scene.frames.at(0).height, options.max_image_size);
}

std::vector<cv::Mat> SceneDepths(const RealScene& scene, const cv::Size& size) {
  std::vector<cv::Mat> depths;
  for (const RealFrame& frame : scene.frames) depths.push_back(SampleDepth(frame, size));
  return depths;
}

}  // namespace

cv::Mat ReadRealFrameDepth(const RealFrame& frame) {
  const cv::Mat png = cv::imread(frame.depth_path, cv::IMREAD_UNCHANGED);
  if (png.empty() || png.type() != CV_16UC1) throw std::runtime_error(frame.depth_path + ": not a 16-bit depth PNG");
  if (png.cols != frame.width || png.rows != frame.height)
    throw std::runtime_error(frame.depth_path + ": " + std::to_string(png.cols) + "x" + std::to_string(png.rows) +
                             ", but its camera is " + std::to_string(frame.width) + "x" + std::to_string(frame.height));
  cv::Mat depth;
  png.convertTo(depth, CV_32F, frame.depth_scale);
  return depth;
}

std::vector<RealViewRef> SpreadViews(const std::vector<RealViewRef>& views, int count) {
  if (count < 0 || count >= static_cast<int>(views.size())) return views;
  std::vector<RealViewRef> spread;
  for (int i = 0; i < count; ++i) spread.push_back(views[static_cast<size_t>(i) * views.size() / count]);
  return spread;
}

std::vector<RealScene> ReadRealScenes(const std::string& root, const RealSceneReadOptions& options) {
  if (!std::filesystem::is_directory(root)) throw std::runtime_error(root + ": not a folder of real scenes");
  const std::map<std::string, std::string> flags = ManifestFlags(root);
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(root))
    if (entry.is_directory() && std::filesystem::is_directory(entry.path() / "sparse"))
      names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  names.erase(std::remove_if(names.begin(), names.end(),
                             [&](const std::string& name) {
                               const auto flag = flags.find(name);
                               return flag != flags.end() &&
                                      std::find(options.skipped_flags.begin(), options.skipped_flags.end(),
                                                flag->second) != options.skipped_flags.end();
                             }),
              names.end());
  if (options.max_samples >= 0 && static_cast<int>(names.size()) > options.max_samples)
    names.resize(options.max_samples);
  if (names.empty()) throw std::runtime_error(root + ": no sample folders (<name>/sparse, images, gt_depth)");

  // Frames of every sample, and which samples hold the same image bytes (union-find over samples).
  struct SampleFrames {
    std::string name;
    std::vector<RealFrame> frames;
    std::vector<uint64_t> keys;  // hash of the image bytes
  };
  std::vector<SampleFrames> samples;
  std::map<uint64_t, std::vector<std::pair<size_t, size_t>>> holders;  // key -> (sample, frame)
  for (const std::string& name : names) {
    const std::string dir = root + "/" + name;
    const SparseModel model = ReadSparseModelText(dir + "/sparse");
    std::vector<const Image*> images;
    for (const auto& [id, image] : model.images) images.push_back(&image);
    if (images.size() < 2) throw std::runtime_error(dir + "/sparse: expected at least two images");
    std::sort(images.begin(), images.end(), [](const Image* a, const Image* b) { return a->name < b->name; });
    SampleFrames sample;
    sample.name = name;
    const double scale = DepthScale(dir);
    for (const Image* image : images) {
      const Camera& camera = model.cameras.at(image->camera_id);
      RealFrame frame;
      frame.sample = name;
      frame.image_path = dir + "/images/" + image->name;
      frame.depth_path = dir + "/gt_depth/" + std::filesystem::path(image->name).stem().string() + ".png";
      if (!std::filesystem::exists(frame.depth_path))
        throw std::runtime_error(frame.depth_path + ": missing ground-truth depth of " + image->name);
      frame.depth_scale = scale;
      frame.width = static_cast<int>(camera.width);
      frame.height = static_cast<int>(camera.height);
      frame.K = camera.K();
      frame.R = image->R();
      frame.t = image->tvec;
      const uint64_t key = StableHash(ReadFileContents(frame.image_path));
      holders[key].emplace_back(samples.size(), sample.frames.size());
      sample.keys.push_back(key);
      sample.frames.push_back(frame);
    }
    samples.push_back(std::move(sample));
  }
  std::vector<size_t> parent(samples.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  if (options.merge_shared_frames) {
    for (const auto& [key, held] : holders) {
      const RealFrame& first = samples[held[0].first].frames[held[0].second];
      for (size_t h = 1; h < held.size(); ++h) {
        const RealFrame& other = samples[held[h].first].frames[held[h].second];
        if ((first.R - other.R).norm() > 1e-4 || (first.t - other.t).norm() > 1e-4 * (1 + first.t.norm()))
          throw std::runtime_error(root + ": " + first.sample + " and " + other.sample + " hold the same image (" +
                                   other.image_path + ") with different poses: not one world frame");
        parent[find(held[h].first)] = find(held[0].first);
      }
    }
  }
  // Scenes in the order of their first sample; a frame held by several samples appears once.
  std::map<size_t, size_t> scene_of_root;
  std::vector<RealScene> scenes;
  std::vector<std::vector<uint64_t>> scene_keys;
  for (size_t i = 0; i < samples.size(); ++i) {
    const size_t root_index = find(i);
    auto [it, inserted] = scene_of_root.emplace(root_index, scenes.size());
    if (inserted) {
      scenes.emplace_back();
      scene_keys.emplace_back();
    }
    RealScene& scene = scenes[it->second];
    scene.name += (scene.name.empty() ? "" : "+") + samples[i].name;
    for (size_t f = 0; f < samples[i].frames.size(); ++f) {
      std::vector<uint64_t>& keys = scene_keys[it->second];
      if (std::find(keys.begin(), keys.end(), samples[i].keys[f]) != keys.end()) continue;
      keys.push_back(samples[i].keys[f]);
      scene.frames.push_back(samples[i].frames[f]);
    }
  }
  return scenes;
}

void RealSampleOptions::Check() const {
  auto fail = [](const std::string& message) { throw std::invalid_argument("RealSampleOptions: " + message); };
  if (max_image_size != -1 && max_image_size < 64) fail("max_image_size must be -1 (full size) or >= 64");
  if (max_sources < 1) fail("max_sources must be >= 1");
  if (!(min_source_overlap >= 0 && min_source_overlap <= 1)) fail("min_source_overlap must be in [0, 1]");
  range.Check();
}

TrainingSample LoadRealSample(const RealScene& scene, int reference, const RealSampleOptions& options,
                              RealSourceChoice* choice) {
  options.Check();
  if (reference < 0 || reference >= static_cast<int>(scene.frames.size()))
    throw std::invalid_argument("LoadRealSample: " + scene.name + " has no frame " + std::to_string(reference));
  const cv::Size size = SceneSampleSize(scene, options);
  const std::vector<cv::Mat> depths = SceneDepths(scene, size);
  const RealSourceChoice sources = ChooseSources(scene, reference, depths, size, options);
  if (choice != nullptr) *choice = sources;

  auto view_of = [&](int index) {
    const RealFrame& frame = scene.frames[index];
    const cv::Mat image = cv::imread(frame.image_path, cv::IMREAD_COLOR);
    if (image.empty()) throw std::runtime_error(frame.image_path + ": cannot read");
    if (image.cols != frame.width || image.rows != frame.height)
      throw std::runtime_error(frame.image_path + ": size differs from its camera in " + frame.sample + "/sparse");
    InputView view{frame.ScaledTo(size.width, size.height), image};
    if (image.size() != size) cv::resize(image, view.image, size, 0, 0, cv::INTER_AREA);
    return view;
  };
  TrainingSample sample;
  sample.reference = view_of(reference);
  sample.depth = depths[reference];
  for (int source : sources.frames) {
    sample.sources.push_back(view_of(source));
    sample.source_depths.push_back(depths[source]);
  }
  std::vector<double> values(sample.depth.begin<float>(), sample.depth.end<float>());
  const DepthRange range = DepthRangeFromDepths(std::move(values), scene.frames[reference].depth_path, options.range);
  sample.depth_min = range.min;
  sample.depth_max = range.max;
  if (options.ground_truth_seen_only && !sample.sources.empty()) {
    std::vector<DepthView> source_views;
    for (size_t s = 0; s < sample.sources.size(); ++s)
      source_views.push_back(ToDepthView(sample.sources[s], sample.source_depths[s]));
    sample.depth = MaskedDepth(
        sample.depth, SeenBySources(ToDepthView(sample.reference, sample.depth), source_views, kRealSeenTolerance));
  }
  return sample;
}

std::vector<PhotometricPoseRefinementResult> RegisterSourcePoses(TrainingSample* sample, const std::string& where) {
  auto gray = [](const cv::Mat& image) {
    cv::Mat out;
    if (image.channels() == 3)
      cv::cvtColor(image, out, cv::COLOR_BGR2GRAY);
    else
      out = image;
    return out;
  };
  const cv::Mat reference_gray = gray(sample->reference.image);
  std::vector<PhotometricPoseRefinementResult> results;
  for (InputView& source : sample->sources) {
    PhotometricPoseRefinementResult refined;
    try {
      refined = RefineSourcePose(reference_gray, sample->depth, sample->reference.K, sample->reference.R,
                                 sample->reference.t, gray(source.image), source.K, source.R, source.t);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(where + ": cannot register a source pose to the images: " + error.what());
    }
    source.R = refined.R;
    source.t = refined.t;
    results.push_back(refined);
  }
  return results;
}

std::vector<RealFrameRegistration> RegisterSceneFrames(RealScene* scene, const RealSampleOptions& options) {
  options.Check();
  const int n = static_cast<int>(scene->frames.size());
  const cv::Size size = SceneSampleSize(*scene, options);
  const std::vector<cv::Mat> depths = SceneDepths(*scene, size);
  // overlap[i][j]: share of frame i's ground truth that frame j sees (at the given poses, within 3 %).
  std::vector<std::vector<double>> overlap(n, std::vector<double>(n, 0.0));
  RealSampleOptions all = options;
  all.max_sources = n;
  for (int i = 0; i < n; ++i) {
    const RealSourceChoice choice = ChooseSources(*scene, i, depths, size, all);
    for (size_t k = 0; k < choice.frames.size(); ++k) overlap[i][choice.frames[k]] = choice.overlaps[k];
  }
  auto gray = [](const std::string& path) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (image.empty()) throw std::invalid_argument(path + ": cannot decode the image");
    return image;
  };
  std::vector<bool> registered(n, false);
  registered[0] = true;
  std::vector<RealFrameRegistration> results;
  while (true) {
    int best_i = -1, best_j = -1;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (registered[i] && !registered[j] && overlap[i][j] > 0 &&
            (best_i < 0 || overlap[i][j] > overlap[best_i][best_j]))
          best_i = i, best_j = j;
    if (best_i < 0) break;
    RealFrame& through = scene->frames[best_i];
    RealFrame& frame = scene->frames[best_j];
    RealFrameRegistration registration;
    registration.frame = best_j;
    registration.through = best_i;
    registration.overlap = overlap[best_i][best_j];
    try {
      registration.result = RefineSourcePose(gray(through.image_path), ReadRealFrameDepth(through), through.K,
                                             through.R, through.t, gray(frame.image_path), frame.K, frame.R, frame.t);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(frame.image_path + ": cannot register its pose through " + through.image_path + ": " +
                                  error.what());
    }
    frame.R = registration.result.R;
    frame.t = registration.result.t;
    registered[best_j] = true;
    results.push_back(registration);
  }
  return results;
}

std::vector<RealViewRef> ListRealViews(const std::vector<RealScene>& scenes, const RealSampleOptions& options,
                                       int min_frames) {
  options.Check();
  std::vector<RealViewRef> views;
  for (size_t s = 0; s < scenes.size(); ++s) {
    const RealScene& scene = scenes[s];
    if (static_cast<int>(scene.frames.size()) < min_frames) continue;
    const cv::Size size = SceneSampleSize(scene, options);
    const std::vector<cv::Mat> depths = SceneDepths(scene, size);
    for (size_t f = 0; f < scene.frames.size(); ++f)
      if (!ChooseSources(scene, static_cast<int>(f), depths, size, options).frames.empty())
        views.push_back(RealViewRef{static_cast<int>(s), static_cast<int>(f)});
  }
  return views;
}

}  // namespace mvs
