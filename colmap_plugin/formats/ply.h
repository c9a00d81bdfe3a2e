// SPDX-License-Identifier: BSD-3-Clause
// PLY files: COLMAP's fused.ply (binary little-endian x y z nx ny nz float, red green blue uchar) and triangle
// meshes (ground truth, Poisson output).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mvs {

struct PlyData {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;        // empty, or one per vertex
  std::vector<std::array<uint8_t, 3>> colors;  // empty, or one per vertex
  std::vector<Eigen::Vector3i> faces;          // triangles (polygons are fan-triangulated on reading)

  // Throws naming `source` when normals / colors do not match the vertices or a face index is out of range.
  void Check(const std::string& source) const;
};

// Reads ascii, binary_little_endian and binary_big_endian files with any property types. The "vertex" element
// must have x, y, z; nx ny nz and red green blue (or diffuse_red ...) are read when present; a "face" element
// with a vertex_indices (or vertex_index) list is read; other elements and properties are skipped. Errors name
// the file and the problem (missing, bad header, truncated data, bad index).
PlyData ReadPly(const std::string& path);
// The same from the file's bytes (what ReadPly reads); `source` names the file in errors.
PlyData ParsePly(const std::string& bytes, const std::string& source);

// Number of vertices the header declares, without reading the data (cheap check of fused.ply).
size_t ReadPlyVertexCount(const std::string& path);

// Binary little-endian: vertex x y z (float) [nx ny nz (float)] [red green blue (uchar)], and, when there
// are faces, face "list uchar int vertex_indices". Written through a temporary file and renamed.
void WritePly(const std::string& path, const PlyData& data);

}  // namespace mvs
