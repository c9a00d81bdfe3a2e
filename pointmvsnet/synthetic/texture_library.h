// SPDX-License-Identifier: BSD-3-Clause
// Photographs used as textures, found in Debian packages (python3-skimage data, opencv-doc examples,
// plasma-workspace-wallpapers, mate-backgrounds), deduplicated and split by a hash of their name into
// train / validation / test sets so training can hold textures out.
#pragma once

#include <opencv2/core.hpp>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace mvs {

enum class TextureSplit { kTrain, kValidation, kTest, kAll };

// "train" | "validation" | "test" | "all"; throws for anything else.
TextureSplit TextureSplitFromName(const std::string& name);
std::string TextureSplitName(TextureSplit split);

// The split a texture belongs to, from a hash of its group only (80% train, 10% validation, 10% test), so the
// assignment does not depend on which other files are installed.
TextureSplit SplitOfTexture(const std::string& texture_name);

// Photos of one subject share a group and so a split: stereo pairs and sequences ("aloeL" / "aloeR",
// "basketball1" / "basketball2", "motorcycle_left" / "_right", "box" / "box_in_scene") must not leak across.
std::string TextureGroup(const std::string& texture_name);

// Folders searched when none are given.
std::vector<std::string> DefaultTextureDirs();

struct TextureFile {
  std::string name;  // identity used for the split, e.g. "skimage/astronaut", "wallpapers/Autumn"
  std::string path;
};

// A texture ready for sampling: a mip pyramid of 8-bit BGR images, level 0 the largest.
struct Texture {
  std::string name;
  std::vector<cv::Mat> levels;  // CV_8UC3, each half the size of the previous
  double detail = 0;            // mean gradient magnitude of a 256-pixel copy (8-bit units): SIFT-friendliness
};

class TextureLibrary {
 public:
  // Scans `dirs` recursively for .jpg/.jpeg/.png photographs, skips non-photographs by name (calibration
  // chessboards, text, logos) and folds several resolutions of one wallpaper into one entry. Throws when
  // no folder exists or nothing usable is found.
  explicit TextureLibrary(const std::vector<std::string>& dirs = DefaultTextureDirs(), int max_size = 1024);

  const std::vector<TextureFile>& files() const { return files_; }
  // Files of one split, in name order.
  std::vector<TextureFile> FilesOfSplit(TextureSplit split) const;

  // Decodes (once, then cached; thread-safe) and scales the longer side to at most max_size. Returns
  // nullptr for images too small or too flat to be useful (fewer than 128 pixels a side, or little
  // detail), so callers can pick another.
  std::shared_ptr<const Texture> Load(const TextureFile& file) const;

  // Picks `count` distinct usable textures of `split`, deterministically from `seed`. Throws naming the
  // split when it holds no usable texture; repeats textures when the split holds fewer than `count`.
  std::vector<std::shared_ptr<const Texture>> Pick(TextureSplit split, int count, uint64_t seed) const;

 private:
  std::vector<TextureFile> files_;
  int max_size_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, std::shared_ptr<const Texture>> cache_;
  mutable std::map<std::string, bool> rejected_;
};

// Mean gradient magnitude of a small grey copy (8-bit units): low for gradients, flat art and blank pages.
double TextureDetail(const cv::Mat& bgr);

// A procedural texture (multi-octave colour noise, rich in corners for SIFT), for tests and as a fallback.
std::shared_ptr<Texture> MakeNoiseTexture(const std::string& name, int size, uint64_t seed);

// Builds the mip pyramid of an 8-bit BGR image (exposed for tests and procedural textures).
std::shared_ptr<Texture> MakeTexture(const std::string& name, const cv::Mat& bgr);

}  // namespace mvs
