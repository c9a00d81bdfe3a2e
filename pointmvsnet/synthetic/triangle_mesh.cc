// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/triangle_mesh.h"

#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/workspace.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace mvs {

void TriangleMesh::Append(const TriangleMesh& part, int material) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), part.vertices.begin(), part.vertices.end());
  normals.insert(normals.end(), part.normals.begin(), part.normals.end());
  uvs.insert(uvs.end(), part.uvs.begin(), part.uvs.end());
  for (const auto& face : part.faces) {
    faces.push_back(face + Eigen::Vector3i::Constant(offset));
    face_materials.push_back(material);
  }
}

void TriangleMesh::TransformUVs(float scale, float angle, const Eigen::Vector2f& offset) {
  const Eigen::Matrix2f rotation = Eigen::Rotation2Df(angle).toRotationMatrix() * scale;
  for (auto& uv : uvs) uv = rotation * uv + offset;
}

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices) box.extend(v.cast<double>());
  return box;
}

TriangleMesh MakeQuad(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v,
                      int nu, int nv) {
  TriangleMesh mesh;
  const Eigen::Vector3f normal = axis_u.cross(axis_v).normalized().cast<float>();
  const double length_u = axis_u.norm();
  const double length_v = axis_v.norm();
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      const double a = static_cast<double>(i) / nu;
      const double b = static_cast<double>(j) / nv;
      mesh.vertices.push_back((origin + a * axis_u + b * axis_v).cast<float>());
      mesh.normals.push_back(normal);
      mesh.uvs.emplace_back(static_cast<float>(a * length_u), static_cast<float>(b * length_v));
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const int v00 = j * (nu + 1) + i;
      const int v10 = v00 + 1;
      const int v01 = v00 + nu + 1;
      const int v11 = v01 + 1;
      mesh.faces.emplace_back(v00, v10, v11);
      mesh.faces.emplace_back(v00, v11, v01);
    }
  }
  mesh.face_materials.assign(mesh.faces.size(), 0);
  return mesh;
}

TriangleMesh MakeBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half_size, const Eigen::Matrix3d& rotation) {
  TriangleMesh mesh;
  const Eigen::Vector3d h = half_size;
  // Each face: a corner and two edges chosen so that u x v points outwards.
  const Eigen::Vector3d ex(2 * h.x(), 0, 0), ey(0, 2 * h.y(), 0), ez(0, 0, 2 * h.z());
  const Eigen::Vector3d lo = -h;
  const Eigen::Vector3d corners[6] = {lo + ex, lo, lo + ey, lo, lo + ez, lo};
  const Eigen::Vector3d us[6] = {ey, ez, ez, ex, ex, ey};
  const Eigen::Vector3d vs[6] = {ez, ey, ex, ez, ey, ex};
  for (int f = 0; f < 6; ++f) {
    TriangleMesh quad = MakeQuad(corners[f], us[f], vs[f]);
    for (auto& v : quad.vertices) v = (center + rotation * v.cast<double>()).cast<float>();
    for (auto& n : quad.normals) n = (rotation * n.cast<double>()).cast<float>();
    mesh.Append(quad, 0);
  }
  return mesh;
}

TriangleMesh MakeSphere(const Eigen::Vector3d& center, double radius, int segments, int rings) {
  TriangleMesh mesh;
  for (int j = 0; j <= rings; ++j) {
    const double polar = M_PI * j / rings;
    for (int i = 0; i <= segments; ++i) {
      const double azimuth = 2.0 * M_PI * i / segments;
      const Eigen::Vector3d n(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth),
                              std::cos(polar));
      mesh.vertices.push_back((center + radius * n).cast<float>());
      mesh.normals.push_back(n.cast<float>());
      // uvs in metres along the surface, so photos keep their scale.
      mesh.uvs.emplace_back(static_cast<float>(azimuth * radius), static_cast<float>(polar * radius));
    }
  }
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < segments; ++i) {
      const int v00 = j * (segments + 1) + i;
      const int v10 = v00 + 1;
      const int v01 = v00 + segments + 1;
      const int v11 = v01 + 1;
      if (j > 0) mesh.faces.emplace_back(v00, v11, v10);
      if (j < rings - 1) mesh.faces.emplace_back(v00, v01, v11);
    }
  }
  mesh.face_materials.assign(mesh.faces.size(), 0);
  return mesh;
}

TriangleMesh MakeCylinder(const Eigen::Vector3d& base, double radius, double height, int segments) {
  TriangleMesh mesh;
  for (int i = 0; i <= segments; ++i) {
    const double azimuth = 2.0 * M_PI * i / segments;
    const Eigen::Vector3d n(std::cos(azimuth), std::sin(azimuth), 0);
    for (int k = 0; k < 2; ++k) {
      mesh.vertices.push_back((base + radius * n + Eigen::Vector3d(0, 0, k * height)).cast<float>());
      mesh.normals.push_back(n.cast<float>());
      mesh.uvs.emplace_back(static_cast<float>(azimuth * radius), static_cast<float>(k * height));
    }
  }
  for (int i = 0; i < segments; ++i) {
    const int a = 2 * i, b = 2 * i + 1, c = 2 * i + 2, d = 2 * i + 3;
    mesh.faces.emplace_back(a, c, d);
    mesh.faces.emplace_back(a, d, b);
  }
  // Caps: a fan around a centre vertex each.
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3f n(0, 0, k == 0 ? -1.0f : 1.0f);
    const int centre = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back((base + Eigen::Vector3d(0, 0, k * height)).cast<float>());
    mesh.normals.push_back(n);
    mesh.uvs.emplace_back(0.0f, 0.0f);
    for (int i = 0; i <= segments; ++i) {
      const double azimuth = 2.0 * M_PI * i / segments;
      mesh.vertices.push_back(
          (base + Eigen::Vector3d(radius * std::cos(azimuth), radius * std::sin(azimuth), k * height)).cast<float>());
      mesh.normals.push_back(n);
      mesh.uvs.emplace_back(static_cast<float>(radius * std::cos(azimuth)),
                            static_cast<float>(radius * std::sin(azimuth)));
    }
    for (int i = 0; i < segments; ++i) {
      if (k == 0) {
        mesh.faces.emplace_back(centre, centre + 2 + i, centre + 1 + i);
      } else {
        mesh.faces.emplace_back(centre, centre + 1 + i, centre + 2 + i);
      }
    }
  }
  mesh.face_materials.assign(mesh.faces.size(), 0);
  return mesh;
}

TriangleMesh MakeHeightField(const std::function<double(double, double)>& height, double x0, double x1, double y0,
                             double y1, int nx, int ny) {
  TriangleMesh mesh;
  const double dx = (x1 - x0) / nx;
  const double dy = (y1 - y0) / ny;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double x = x0 + i * dx;
      const double y = y0 + j * dy;
      mesh.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(height(x, y)));
      // Normal from central differences of the height function.
      const double eps = 0.25 * std::min(dx, dy);
      const double hx = (height(x + eps, y) - height(x - eps, y)) / (2 * eps);
      const double hy = (height(x, y + eps) - height(x, y - eps)) / (2 * eps);
      mesh.normals.push_back(Eigen::Vector3d(-hx, -hy, 1.0).normalized().cast<float>());
      mesh.uvs.emplace_back(static_cast<float>(x - x0), static_cast<float>(y - y0));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int v00 = j * (nx + 1) + i;
      const int v10 = v00 + 1;
      const int v01 = v00 + nx + 1;
      const int v11 = v01 + 1;
      mesh.faces.emplace_back(v00, v10, v11);
      mesh.faces.emplace_back(v00, v11, v01);
    }
  }
  mesh.face_materials.assign(mesh.faces.size(), 0);
  return mesh;
}

void WriteMeshPly(const TriangleMesh& mesh, const std::string& path) {
  PlyData ply;
  ply.vertices = mesh.vertices;
  ply.faces = mesh.faces;
  WritePly(path, ply);
}

}  // namespace mvs
