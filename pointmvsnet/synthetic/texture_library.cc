// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/texture_library.h"

#include "pointmvsnet/synthetic/random.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>
#include <stdexcept>

namespace mvs {

namespace fs = std::filesystem;

double TextureDetail(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  const double scale = 256.0 / std::max(grey.cols, grey.rows);
  if (scale < 1.0) cv::resize(grey, grey, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat gx, gy, magnitude;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3, 0.125);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3, 0.125);
  cv::magnitude(gx, gy, magnitude);
  return cv::mean(magnitude)[0];
}

namespace {

// Names of files that are not photographs (calibration patterns, text, logos, masks, plots).
bool IsNonPhotoName(const std::string& stem) {
  static const std::regex pattern(
      "^(left|right)[0-9]+$|chess|checker|text|logo|digits|alphabet|sudoku|notes|mask|gradient|^pic[0-9]|templ|tmpl|"
      "^ml$|licenseplate|blob|ellipses|palette|phantom|^horse$|^page$|^foo|^cards$|screenshot|_disp$|aloeGT|"
      "hog_|skeleton|truncated|stripes|transparent",
      std::regex::icase);
  return std::regex_search(stem, pattern);
}

std::string SourceTag(const fs::path& root) {
  const std::string text = root.string();
  if (text.find("skimage") != std::string::npos) return "skimage";
  if (text.find("opencv") != std::string::npos) return "opencv";
  std::string tag = root.filename().string();
  if (tag.empty()) tag = root.parent_path().filename().string();
  return tag;
}

// Identity of a file: plasma's "<Name>/contents/images/<W>x<H>.jpg" -> "<Name>", "Foo_3840x2160" -> "Foo".
std::string TextureIdentity(const fs::path& root, const fs::path& file) {
  static const std::regex resolution("^[0-9]+x[0-9]+$");
  static const std::regex resolution_suffix("_[0-9]+x[0-9]+$");
  const fs::path relative = fs::relative(file, root);
  std::string stem = file.stem().string();
  std::vector<std::string> parts;
  for (const auto& part : relative.parent_path()) parts.push_back(part.string());
  if (std::regex_match(stem, resolution)) {
    // Walk up past "images" and "contents" to the wallpaper's own folder.
    std::string owner;
    for (const auto& part : parts) {
      if (part == "contents") break;
      owner = part;
    }
    stem = owner.empty() ? stem : owner;
  } else {
    stem = std::regex_replace(stem, resolution_suffix, "");
  }
  return SourceTag(root) + "/" + stem;
}

bool IsImageExtension(std::string extension) {
  std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
  return extension == ".jpg" || extension == ".jpeg" || extension == ".png";
}

}  // namespace

TextureSplit TextureSplitFromName(const std::string& name) {
  if (name == "train") return TextureSplit::kTrain;
  if (name == "validation") return TextureSplit::kValidation;
  if (name == "test") return TextureSplit::kTest;
  if (name == "all") return TextureSplit::kAll;
  throw std::runtime_error("unknown texture split '" + name + "' (expected train, validation, test or all)");
}

std::string TextureSplitName(TextureSplit split) {
  switch (split) {
    case TextureSplit::kTrain:
      return "train";
    case TextureSplit::kValidation:
      return "validation";
    case TextureSplit::kTest:
      return "test";
    case TextureSplit::kAll:
      return "all";
  }
  return "all";
}

std::string TextureGroup(const std::string& texture_name) {
  const size_t slash = texture_name.rfind('/');
  const std::string source = slash == std::string::npos ? "" : texture_name.substr(0, slash + 1);
  std::string stem = slash == std::string::npos ? texture_name : texture_name.substr(slash + 1);
  if (stem == "left" || stem == "right") return source + "left_right";
  static const std::regex role_suffix("(_in_scene|_original|_modified|_left|_right|_cls|_disp)$", std::regex::icase);
  static const std::regex number_suffix("[0-9]+[a-z]?$");
  static const std::regex view_letter("([a-z])[LRAB]$");  // aloeL / aloeR, leuvenA / leuvenB
  stem = std::regex_replace(stem, role_suffix, "");
  stem = std::regex_replace(stem, number_suffix, "");
  stem = std::regex_replace(stem, view_letter, "$1");
  std::transform(stem.begin(), stem.end(), stem.begin(), ::tolower);
  return source + stem;
}

TextureSplit SplitOfTexture(const std::string& texture_name) {
  const uint64_t bucket = StableHash(TextureGroup(texture_name)) % 10;
  if (bucket == 8) return TextureSplit::kValidation;
  if (bucket == 9) return TextureSplit::kTest;
  return TextureSplit::kTrain;
}

std::vector<std::string> DefaultTextureDirs() {
  return {"/usr/lib/python3/dist-packages/skimage/data", "/usr/share/doc/opencv-doc/examples/data",
          "/usr/share/wallpapers", "/usr/share/backgrounds"};
}

TextureLibrary::TextureLibrary(const std::vector<std::string>& dirs, int max_size) : max_size_(max_size) {
  if (max_size < 128)
    throw std::runtime_error("texture max_size must be at least 128, got " + std::to_string(max_size));
  // identity -> candidate paths; among resolutions of one picture keep the smallest at least ~2x max_size
  // wide (decoding 5K wallpapers is slow), else the largest.
  std::map<std::string, std::vector<fs::path>> candidates;
  bool any_dir = false;
  for (const auto& dir : dirs) {
    std::error_code error;
    if (!fs::is_directory(dir, error)) continue;
    any_dir = true;
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, error);
         it != fs::recursive_directory_iterator(); it.increment(error)) {
      if (error) break;
      if (!it->is_regular_file(error) || !IsImageExtension(it->path().extension().string())) continue;
      const std::string path_text = it->path().string();
      if (path_text.find("/tests/") != std::string::npos || path_text.find("images_dark") != std::string::npos)
        continue;
      if (IsNonPhotoName(it->path().stem().string())) continue;
      candidates[TextureIdentity(dir, it->path())].push_back(it->path());
    }
  }
  if (!any_dir) {
    std::string list;
    for (const auto& dir : dirs) list += (list.empty() ? "" : ", ") + dir;
    throw std::runtime_error("no texture folder exists (searched: " + list +
                             "); install python3-skimage, opencv-doc, plasma-workspace-wallpapers or mate-backgrounds");
  }
  static const std::regex resolution("^([0-9]+)x([0-9]+)$");
  for (auto& [name, paths] : candidates) {
    std::sort(paths.begin(), paths.end());
    fs::path chosen = paths.front();
    if (paths.size() > 1) {
      // Prefer a WxH-named file whose width is closest above 2 * max_size; fall back to the smallest file.
      long best_width = -1;
      for (const auto& path : paths) {
        std::smatch match;
        const std::string stem = path.stem().string();
        if (!std::regex_match(stem, match, resolution)) continue;
        const long width = std::max(std::stol(match[1]), std::stol(match[2]));
        const bool better = best_width < 0 ||
                            (width >= 2 * max_size && (best_width < 2 * max_size || width < best_width)) ||
                            (best_width < 2 * max_size && width > best_width);
        if (better) {
          best_width = width;
          chosen = path;
        }
      }
      if (best_width < 0) {
        chosen = *std::min_element(paths.begin(), paths.end(), [](const fs::path& a, const fs::path& b) {
          return fs::file_size(a) < fs::file_size(b);
        });
      }
    }
    files_.push_back(TextureFile{name, chosen.string()});
  }
  if (files_.empty()) throw std::runtime_error("no texture photographs found in the texture folders");
}

std::vector<TextureFile> TextureLibrary::FilesOfSplit(TextureSplit split) const {
  std::vector<TextureFile> result;
  for (const auto& file : files_) {
    if (split == TextureSplit::kAll || SplitOfTexture(file.name) == split) result.push_back(file);
  }
  return result;
}

std::shared_ptr<Texture> MakeTexture(const std::string& name, const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::runtime_error("texture '" + name + "' must be 8-bit BGR");
  auto texture = std::make_shared<Texture>();
  texture->name = name;
  texture->levels.push_back(bgr.clone());
  texture->detail = TextureDetail(bgr);
  while (std::min(texture->levels.back().cols, texture->levels.back().rows) >= 8) {
    const cv::Mat& last = texture->levels.back();
    cv::Mat next;
    cv::resize(last, next, cv::Size(std::max(1, last.cols / 2), std::max(1, last.rows / 2)), 0, 0, cv::INTER_AREA);
    texture->levels.push_back(next);
  }
  return texture;
}

std::shared_ptr<Texture> MakeNoiseTexture(const std::string& name, int size, uint64_t seed) {
  if (size < 8) throw std::runtime_error("noise texture size must be at least 8");
  Random random(seed);
  cv::Mat accumulated(size, size, CV_32FC3, cv::Scalar::all(0));
  float weight = 1.0f, total = 0.0f;
  for (int cells = 4; cells <= size / 2; cells *= 2) {
    cv::Mat coarse(cells, cells, CV_32FC3);
    for (int r = 0; r < cells; ++r) {
      for (int c = 0; c < cells; ++c) {
        coarse.at<cv::Vec3f>(r, c) =
            cv::Vec3f(static_cast<float>(random.Uniform()), static_cast<float>(random.Uniform()),
                      static_cast<float>(random.Uniform()));
      }
    }
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(size, size), 0, 0, cells >= size / 4 ? cv::INTER_NEAREST : cv::INTER_LINEAR);
    accumulated += weight * fine;
    total += weight;
    weight *= 0.8f;
  }
  cv::Mat bgr;
  accumulated.convertTo(bgr, CV_8UC3, 255.0 / total);
  return MakeTexture(name, bgr);
}

std::shared_ptr<const Texture> TextureLibrary::Load(const TextureFile& file) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = cache_.find(file.path); it != cache_.end()) return it->second;
    if (rejected_.count(file.path)) return nullptr;
  }
  // Big JPEGs decode much faster at reduced size; keep at least max_size on the longer side.
  int flags = cv::IMREAD_COLOR;
  std::error_code error;
  const auto bytes = fs::file_size(file.path, error);
  const std::string extension = fs::path(file.path).extension().string();
  if (!error && bytes > 1500000 && (extension == ".jpg" || extension == ".jpeg")) flags = cv::IMREAD_REDUCED_COLOR_2;
  cv::Mat image = cv::imread(file.path, flags);
  if (flags != cv::IMREAD_COLOR && !image.empty() && std::max(image.cols, image.rows) < max_size_) {
    image = cv::imread(file.path, cv::IMREAD_COLOR);
  }
  std::shared_ptr<const Texture> texture;
  if (!image.empty() && std::min(image.cols, image.rows) >= 128) {
    const double scale = static_cast<double>(max_size_) / std::max(image.cols, image.rows);
    if (scale < 1.0) cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
    if (TextureDetail(image) >= 4.0) texture = MakeTexture(file.name, image);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (texture) {
    cache_[file.path] = texture;
  } else {
    rejected_[file.path] = true;
  }
  return texture;
}

std::vector<std::shared_ptr<const Texture>> TextureLibrary::Pick(TextureSplit split, int count, uint64_t seed) const {
  std::vector<TextureFile> pool = FilesOfSplit(split);
  Random random(seed);
  // Fisher-Yates with our portable generator, then take usable files in that order.
  for (int i = static_cast<int>(pool.size()) - 1; i > 0; --i) std::swap(pool[i], pool[random.UniformInt(0, i)]);
  std::vector<std::shared_ptr<const Texture>> picked;
  for (const auto& file : pool) {
    if (static_cast<int>(picked.size()) >= count) break;
    if (auto texture = Load(file)) picked.push_back(texture);
  }
  if (picked.empty()) {
    throw std::runtime_error("the '" + TextureSplitName(split) + "' texture split holds no usable photograph (" +
                             std::to_string(pool.size()) +
                             " files); install plasma-workspace-wallpapers / mate-backgrounds");
  }
  for (size_t i = 0; static_cast<int>(picked.size()) < count; ++i) picked.push_back(picked[i]);
  return picked;
}

}  // namespace mvs
