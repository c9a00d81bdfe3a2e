// SPDX-License-Identifier: BSD-3-Clause
// Builds synthetic scenes (geometry, photo textures, light, cameras) from SceneOptions, deterministically:
// the same options and the same installed photos give the same scene, byte for byte.
#pragma once

#include "pointmvsnet/synthetic/scene.h"
#include "pointmvsnet/synthetic/texture_library.h"

namespace mvs {

// Uses `library` for photos (keep one library across many scenes: decoded photos are cached).
Scene GenerateScene(const SceneOptions& options, const TextureLibrary& library);
// Uses the given textures (e.g. procedural ones, or a caller's own selection) instead of picking photos.
Scene GenerateScene(const SceneOptions& options, const std::vector<std::shared_ptr<const Texture>>& textures);
// Opens a TextureLibrary on options.texture_dirs (or the default folders) for this one scene.
Scene GenerateScene(const SceneOptions& options);

// The folders named by a comma-separated list; DefaultTextureDirs() when `list` is empty.
std::vector<std::string> TextureDirsFromList(const std::string& list);

}  // namespace mvs
