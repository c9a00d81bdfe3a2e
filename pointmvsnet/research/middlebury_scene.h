// SPDX-License-Identifier: BSD-3-Clause
// What `import_middlebury` runs: a Middlebury multi-view stereo folder (images and <name>_par.txt, one line an image:
// "name k11 .. k33 r11 .. r33 t1 t2 t3", the projection K [R t]) as a scene folder for
// scripts/sparse_from_known_poses.sh: images/ and a COLMAP text model sparse/ with one PINHOLE camera and the known
// poses, no 3D points yet.
#pragma once

#include <string>

namespace mvs {

struct MiddleburyScene {
  int num_images = 0;
  int width = 0;
  int height = 0;
};

// Throws naming the file and line for a missing _par.txt, a line without 22 fields, intrinsics that differ between
// images, skew, a rotation that is not one, or an image that cannot be read.
MiddleburyScene ImportMiddleburyScene(const std::string& data_path, const std::string& output_path);

}  // namespace mvs
