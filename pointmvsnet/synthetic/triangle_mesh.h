// SPDX-License-Identifier: BSD-3-Clause
// Triangle meshes of synthetic scenes: per-vertex normals and texture coordinates, a material per face,
// primitive builders (boxes, spheres, cylinders, subdivided quads, height fields) and binary PLY output.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <functional>
#include <string>
#include <vector>

namespace mvs {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;  // world coordinates
  std::vector<Eigen::Vector3f> normals;   // unit, per vertex
  std::vector<Eigen::Vector2f> uvs;       // texture coordinates in texture widths (repeating)
  std::vector<Eigen::Vector3i> faces;
  std::vector<int> face_materials;  // index into Scene::materials, per face

  size_t NumFaces() const { return faces.size(); }
  // Appends `part`, shifting its indices, and gives all its faces `material`.
  void Append(const TriangleMesh& part, int material);
  // Maps every uv through uv' = scale * Rot(angle) * uv + offset (placing a photo on a surface).
  void TransformUVs(float scale, float angle, const Eigen::Vector2f& offset);
  Eigen::AlignedBox3d Bounds() const;
};

// Axis-aligned box (before `rotation`) with flat faces and uvs in metres on each face.
TriangleMesh MakeBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half_size,
                     const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity());
TriangleMesh MakeSphere(const Eigen::Vector3d& center, double radius, int segments = 24, int rings = 12);
// Vertical (along z) cylinder standing on `base`, with caps.
TriangleMesh MakeCylinder(const Eigen::Vector3d& base, double radius, double height, int segments = 16);
// Quad origin + [0,1]^2 spanned by axis_u, axis_v, split into nu x nv cells; normal = axis_u x axis_v.
TriangleMesh MakeQuad(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v,
                      int nu = 1, int nv = 1);
// Surface z = height(x, y) over [x0, x1] x [y0, y1] on an nx x ny grid of cells, smooth normals.
TriangleMesh MakeHeightField(const std::function<double(double, double)>& height, double x0, double x1, double y0,
                             double y1, int nx, int ny);

// Binary little-endian PLY: float x y z, uchar-count int vertex_indices. Written atomically.
void WriteMeshPly(const TriangleMesh& mesh, const std::string& path);

}  // namespace mvs
