// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/renderer.h"

#include "pointmvsnet/synthetic/random.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mvs {

namespace {

constexpr int kSubpixelBits = 8;  // coverage is decided on a 1/256-sample fixed-point grid (watertight)
constexpr double kSubpixelScale = 1 << kSubpixelBits;

// A vertex of a triangle clipped to the view frustum, in camera coordinates.
struct ClipVertex {
  Eigen::Vector3d position;
  Eigen::Vector2f uv;
  Eigen::Vector3f normal;  // camera frame
};

struct ClippedTriangle {
  ClipVertex v[3];
  Eigen::Vector3d plane_normal;  // of the original face, camera frame
  double plane_offset = 0;       // plane_normal . X for X on the face
  int face = 0;
};

// A clipped triangle set up for one sampling grid: sample (i, j) is image coordinate ((i + o) / s, (j + o) / s).
struct RasterTriangle {
  int64_t x[3], y[3];  // fixed-point sample coordinates, counter-clockwise in the edge-function sense
  float sx[3], sy[3];  // the same in floating point (shading barycentrics)
  float inv_z[3];      // 1 / z at the vertices (perspective-correct interpolation)
  float bary_a[3], bary_b[3], bary_c[3];  // screen barycentric k = a*x + b*y + c
  int min_x, max_x, min_y, max_y;
  double inv_z_a, inv_z_b, inv_z_c;  // exact 1/z = a*i + b*j + c from the face plane
  int clipped = 0;                   // index into the clipped triangles
  int order[3] = {0, 1, 2};          // vertex order of the clipped triangle after orientation fix
};

struct Grid {
  int width, height;
  double scale, offset;
};

// Planes a . X + b >= 0 (camera frame) bounding the frustum: near, and four side planes with a guard band
// that keeps projected coordinates small enough for fixed-point arithmetic.
struct ClipPlane {
  Eigen::Vector3d a;
  double b;
  double Distance(const Eigen::Vector3d& x) const { return a.dot(x) + b; }
};

std::vector<ClipPlane> FrustumPlanes(const SceneCamera& camera, double near) {
  const double guard = std::max(camera.width, camera.height);
  return {
      {{0, 0, 1}, -near},
      {{camera.K(0, 0), 0, camera.K(0, 2) + guard}, 0},
      {{-camera.K(0, 0), 0, camera.width + guard - camera.K(0, 2)}, 0},
      {{0, camera.K(1, 1), camera.K(1, 2) + guard}, 0},
      {{0, -camera.K(1, 1), camera.height + guard - camera.K(1, 2)}, 0},
  };
}

ClipVertex Lerp(const ClipVertex& p, const ClipVertex& q, double t) {
  ClipVertex r;
  r.position = p.position + t * (q.position - p.position);
  r.uv = p.uv + static_cast<float>(t) * (q.uv - p.uv);
  r.normal = p.normal + static_cast<float>(t) * (q.normal - p.normal);
  return r;
}

// Sutherland-Hodgman against all planes; appends the fan triangles to `out`.
void ClipTriangle(const ClipVertex (&input)[3], const std::vector<ClipPlane>& planes,
                  const Eigen::Vector3d& plane_normal, double plane_offset, int face,
                  std::vector<ClippedTriangle>* out) {
  bool all_inside = true;
  for (const auto& plane : planes) {
    const double d0 = plane.Distance(input[0].position);
    const double d1 = plane.Distance(input[1].position);
    const double d2 = plane.Distance(input[2].position);
    if (d0 < 0 && d1 < 0 && d2 < 0) return;
    if (d0 < 0 || d1 < 0 || d2 < 0) all_inside = false;
  }
  if (all_inside) {
    ClippedTriangle triangle;
    for (int k = 0; k < 3; ++k) triangle.v[k] = input[k];
    triangle.plane_normal = plane_normal;
    triangle.plane_offset = plane_offset;
    triangle.face = face;
    out->push_back(triangle);
    return;
  }
  std::vector<ClipVertex> polygon(input, input + 3), next;
  for (const auto& plane : planes) {
    next.clear();
    for (size_t k = 0; k < polygon.size(); ++k) {
      const ClipVertex& p = polygon[k];
      const ClipVertex& q = polygon[(k + 1) % polygon.size()];
      const double dp = plane.Distance(p.position);
      const double dq = plane.Distance(q.position);
      if (dp >= 0) next.push_back(p);
      if ((dp >= 0) != (dq >= 0)) next.push_back(Lerp(p, q, dp / (dp - dq)));
    }
    polygon.swap(next);
    if (polygon.size() < 3) return;
  }
  for (size_t k = 1; k + 1 < polygon.size(); ++k) {
    ClippedTriangle triangle;
    triangle.v[0] = polygon[0];
    triangle.v[1] = polygon[k];
    triangle.v[2] = polygon[k + 1];
    triangle.plane_normal = plane_normal;
    triangle.plane_offset = plane_offset;
    triangle.face = face;
    out->push_back(triangle);
  }
}

std::vector<ClippedTriangle> ClipScene(const Scene& scene, const SceneCamera& camera) {
  const TriangleMesh& mesh = scene.mesh;
  const Eigen::Matrix3d R = camera.R;
  const Eigen::Vector3d t = camera.t;
  // Near plane relative to the scene size keeps depth precision without cutting visible geometry.
  const double near = 1e-3;
  const auto planes = FrustumPlanes(camera, near);
  std::vector<Eigen::Vector3d> camera_points(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) camera_points[i] = R * mesh.vertices[i].cast<double>() + t;
  const Eigen::Matrix3f Rf = R.cast<float>();
  std::vector<ClippedTriangle> clipped;
  clipped.reserve(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    ClipVertex v[3];
    for (int k = 0; k < 3; ++k) {
      v[k].position = camera_points[face[k]];
      v[k].uv = mesh.uvs[face[k]];
      v[k].normal = Rf * mesh.normals[face[k]];
    }
    const Eigen::Vector3d normal = (v[1].position - v[0].position).cross(v[2].position - v[0].position);
    const double length = normal.norm();
    if (!(length > 0)) continue;
    const Eigen::Vector3d unit = normal / length;
    ClipTriangle(v, planes, unit, unit.dot(v[0].position), static_cast<int>(f), &clipped);
  }
  return clipped;
}

int64_t EdgeFunction(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

// Tie-break for samples exactly on an edge: of the two triangles sharing an edge (traversing it in opposite
// directions), exactly one owns it, so shared edges have neither holes nor double hits.
int64_t EdgeBias(int64_t ax, int64_t ay, int64_t bx, int64_t by) {
  const int64_t dx = bx - ax, dy = by - ay;
  return (dy > 0 || (dy == 0 && dx < 0)) ? 0 : -1;
}

std::vector<RasterTriangle> SetupRaster(const SceneCamera& camera, const std::vector<ClippedTriangle>& clipped,
                                        const Grid& grid) {
  std::vector<RasterTriangle> raster;
  raster.reserve(clipped.size());
  const double s = grid.scale, o = grid.offset;
  for (size_t index = 0; index < clipped.size(); ++index) {
    const ClippedTriangle& tri = clipped[index];
    const double h = tri.plane_offset;
    // A face whose plane (nearly) passes through the camera centre is seen edge-on: no area.
    if (std::abs(h) < 1e-12) continue;
    RasterTriangle r;
    double fx[3], fy[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = tri.v[k].position;
      const double u = camera.K(0, 0) * p.x() / p.z() + camera.K(0, 2);
      const double v = camera.K(1, 1) * p.y() / p.z() + camera.K(1, 2);
      fx[k] = s * u - o;
      fy[k] = s * v - o;
    }
    int64_t X[3], Y[3];
    for (int k = 0; k < 3; ++k) {
      X[k] = std::llround(fx[k] * kSubpixelScale);
      Y[k] = std::llround(fy[k] * kSubpixelScale);
    }
    const int64_t area = EdgeFunction(X[0], Y[0], X[1], Y[1], X[2], Y[2]);
    if (area == 0) continue;
    if (area < 0) {
      r.order[1] = 2;
      r.order[2] = 1;
    }
    for (int k = 0; k < 3; ++k) {
      const int src = r.order[k];
      r.x[k] = X[src];
      r.y[k] = Y[src];
      r.sx[k] = static_cast<float>(fx[src]);
      r.sy[k] = static_cast<float>(fy[src]);
      r.inv_z[k] = static_cast<float>(1.0 / tri.v[src].position.z());
    }
    const double min_fx = std::min({fx[0], fx[1], fx[2]}), max_fx = std::max({fx[0], fx[1], fx[2]});
    const double min_fy = std::min({fy[0], fy[1], fy[2]}), max_fy = std::max({fy[0], fy[1], fy[2]});
    r.min_x = std::max(0, static_cast<int>(std::ceil(min_fx - 1e-3)) - 1);
    r.max_x = std::min(grid.width - 1, static_cast<int>(std::floor(max_fx + 1e-3)) + 1);
    r.min_y = std::max(0, static_cast<int>(std::ceil(min_fy - 1e-3)) - 1);
    r.max_y = std::min(grid.height - 1, static_cast<int>(std::floor(max_fy + 1e-3)) + 1);
    if (r.min_x > r.max_x || r.min_y > r.max_y) continue;
    // 1/z = (n . d) / h with d = ((u - cx)/fx, (v - cy)/fy, 1) and u = (i + o)/s.
    const Eigen::Vector3d& n = tri.plane_normal;
    r.inv_z_a = n.x() / (camera.K(0, 0) * s * h);
    r.inv_z_b = n.y() / (camera.K(1, 1) * s * h);
    r.inv_z_c = (n.x() * (o / s - camera.K(0, 2)) / camera.K(0, 0) + n.y() * (o / s - camera.K(1, 2)) / camera.K(1, 1) +
                 n.z()) /
                h;
    r.clipped = static_cast<int>(index);
    const double area_f = (fx[r.order[1]] - fx[r.order[0]]) * (fy[r.order[2]] - fy[r.order[0]]) -
                          (fy[r.order[1]] - fy[r.order[0]]) * (fx[r.order[2]] - fx[r.order[0]]);
    if (!(std::abs(area_f) > 0)) continue;
    for (int e = 0; e < 3; ++e) {
      const int a = r.order[(e + 1) % 3], c = r.order[(e + 2) % 3];
      // b_e = ((xc - xa)(y - ya) - (yc - ya)(x - xa)) / area
      r.bary_a[e] = static_cast<float>(-(fy[c] - fy[a]) / area_f);
      r.bary_b[e] = static_cast<float>((fx[c] - fx[a]) / area_f);
      r.bary_c[e] = static_cast<float>(((fy[c] - fy[a]) * fx[a] - (fx[c] - fx[a]) * fy[a]) / area_f);
    }
    raster.push_back(r);
  }
  return raster;
}

// Z-buffers rows [row_begin, row_end) of a grid: nearest triangle index a sample (-1 = none) and its inverse
// depth (larger = nearer; comparing 1/z saves a division a sample).
void RasterizeRows(const std::vector<RasterTriangle>& raster, const Grid& grid, int row_begin, int row_end,
                   float* inv_depth, int* triangle_ids) {
  const int width = grid.width;
  std::fill(inv_depth + static_cast<size_t>(row_begin) * width, inv_depth + static_cast<size_t>(row_end) * width, 0.0f);
  std::fill(triangle_ids + static_cast<size_t>(row_begin) * width, triangle_ids + static_cast<size_t>(row_end) * width,
            -1);
  for (size_t index = 0; index < raster.size(); ++index) {
    const RasterTriangle& r = raster[index];
    const int y0 = std::max(r.min_y, row_begin);
    const int y1 = std::min(r.max_y, row_end - 1);
    if (y0 > y1) continue;
    int64_t step_x[3], bias[3];
    for (int e = 0; e < 3; ++e) {
      const int a = (e + 1) % 3, b = (e + 2) % 3;  // edge opposite vertex e
      step_x[e] = -(r.y[b] - r.y[a]) * static_cast<int64_t>(kSubpixelScale);
      bias[e] = EdgeBias(r.x[a], r.y[a], r.x[b], r.y[b]);
    }
    const int64_t px0 = static_cast<int64_t>(r.min_x) << kSubpixelBits;
    for (int y = y0; y <= y1; ++y) {
      const int64_t py = static_cast<int64_t>(y) << kSubpixelBits;
      int64_t w[3];
      for (int e = 0; e < 3; ++e) {
        const int a = (e + 1) % 3, b = (e + 2) % 3;
        w[e] = EdgeFunction(r.x[a], r.y[a], r.x[b], r.y[b], px0, py) + bias[e];
      }
      float* depth_row = inv_depth + static_cast<size_t>(y) * width;
      int* id_row = triangle_ids + static_cast<size_t>(y) * width;
      const double inv_z_row = r.inv_z_b * y + r.inv_z_c;
      for (int x = r.min_x; x <= r.max_x; ++x) {
        if ((w[0] | w[1] | w[2]) >= 0) {
          const float inv_z = static_cast<float>(r.inv_z_a * x + inv_z_row);
          if (inv_z > depth_row[x]) {
            depth_row[x] = inv_z;
            id_row[x] = static_cast<int>(index);
          }
        }
        w[0] += step_x[0];
        w[1] += step_x[1];
        w[2] += step_x[2];
      }
    }
  }
}

void RasterizeGrid(const std::vector<RasterTriangle>& raster, const Grid& grid, std::vector<float>* depth,
                   std::vector<int>* triangle_ids) {
  depth->resize(static_cast<size_t>(grid.width) * grid.height);
  triangle_ids->resize(depth->size());
  const int band_height = 32;
  const int num_bands = (grid.height + band_height - 1) / band_height;
  cv::parallel_for_(cv::Range(0, num_bands), [&](const cv::Range& range) {
    for (int band = range.start; band < range.end; ++band) {
      RasterizeRows(raster, grid, band * band_height, std::min(grid.height, (band + 1) * band_height), depth->data(),
                    triangle_ids->data());
    }
  });
}

// Perspective-correct barycentric weights of sample (x, y) in a raster triangle, in clipped-vertex order.
// Points outside the triangle extrapolate (texture footprints are taken one pixel away).
void Barycentrics(const RasterTriangle& r, float x, float y, float weights[3]) {
  float w[3];
  float sum = 0;
  for (int k = 0; k < 3; ++k) {
    w[k] = (r.bary_a[k] * x + r.bary_b[k] * y + r.bary_c[k]) * r.inv_z[k];
    sum += w[k];
  }
  const float inv_sum = sum > 1e-20f ? 1.0f / sum : 0.0f;
  for (int k = 0; k < 3; ++k) weights[r.order[k]] = inv_sum > 0 ? w[k] * inv_sum : 1.0f / 3.0f;
}

// Folds a texel coordinate into [0, 2n) for mirrored repeat, without integer division.
inline float FoldCoordinate(float x, float n) {
  const float period = 2 * n;
  return x - period * std::floor(x * (1.0f / period));
}

inline int MirrorFolded(int i, int n) { return i < n ? i : 2 * n - 1 - i; }

// Bilinear lookup with mirrored repeat; uv in texture widths of level 0.
Eigen::Vector3f SampleLevel(const Texture& texture, int level, const Eigen::Vector2f& uv) {
  const cv::Mat& image = texture.levels[level];
  const int w = image.cols, h = image.rows;
  const float x = FoldCoordinate(uv.x() * static_cast<float>(w) - 0.5f, static_cast<float>(w));
  const float y = FoldCoordinate(uv.y() * static_cast<float>(w) - 0.5f, static_cast<float>(h));
  int ix = std::min(static_cast<int>(x), 2 * w - 1), iy = std::min(static_cast<int>(y), 2 * h - 1);
  const float ax = x - ix, ay = y - iy;
  const int x0 = MirrorFolded(ix, w), x1 = MirrorFolded(ix + 1 == 2 * w ? 0 : ix + 1, w);
  const int y0 = MirrorFolded(iy, h), y1 = MirrorFolded(iy + 1 == 2 * h ? 0 : iy + 1, h);
  const uint8_t* row0 = image.ptr<uint8_t>(y0);
  const uint8_t* row1 = image.ptr<uint8_t>(y1);
  Eigen::Vector3f result;
  for (int c = 0; c < 3; ++c) {
    const float p00 = row0[3 * x0 + c], p01 = row0[3 * x1 + c], p10 = row1[3 * x0 + c], p11 = row1[3 * x1 + c];
    const float top = p00 + ax * (p01 - p00);
    const float bottom = p10 + ax * (p11 - p10);
    result[c] = (top + ay * (bottom - top)) * (1.0f / 255.0f);
  }
  return result;
}

// Trilinear lookup: `lod` = log2 of the pixel footprint in level-0 texels.
Eigen::Vector3f SampleTexture(const Texture& texture, float lod, const Eigen::Vector2f& uv) {
  const int last = static_cast<int>(texture.levels.size()) - 1;
  if (!(lod > 0)) return SampleLevel(texture, 0, uv);
  if (lod >= last) return SampleLevel(texture, last, uv);
  const int level = static_cast<int>(lod);
  const float blend = lod - level;
  return (1 - blend) * SampleLevel(texture, level, uv) + blend * SampleLevel(texture, level + 1, uv);
}

struct ShadingContext {
  const Scene& scene;
  const SceneCamera& camera;
  const std::vector<ClippedTriangle>& clipped;
  const std::vector<RasterTriangle>& raster;
  const Grid& grid;
  Eigen::Vector3f light, ambient, diffuse;  // camera frame / BGR
};

// Radiance (BGR, before exposure) of raster triangle `id` at sample-grid position (x, y); `step` is one pixel
// in sample units, for the texture footprint.
Eigen::Vector3f Shade(const ShadingContext& context, int id, float x, float y, float step) {
  const RasterTriangle& r = context.raster[id];
  const ClippedTriangle& tri = context.clipped[r.clipped];
  float w[3], wx[3], wy[3];
  Barycentrics(r, x, y, w);
  Barycentrics(r, x + step, y, wx);
  Barycentrics(r, x, y + step, wy);
  const Eigen::Vector2f uv = w[0] * tri.v[0].uv + w[1] * tri.v[1].uv + w[2] * tri.v[2].uv;
  const Eigen::Vector2f uv_x = wx[0] * tri.v[0].uv + wx[1] * tri.v[1].uv + wx[2] * tri.v[2].uv;
  const Eigen::Vector2f uv_y = wy[0] * tri.v[0].uv + wy[1] * tri.v[1].uv + wy[2] * tri.v[2].uv;
  const Material& material = context.scene.materials[context.scene.mesh.face_materials[tri.face]];
  const Texture& texture = *context.scene.textures[material.texture];
  const float texels = static_cast<float>(texture.levels[0].cols);
  const float footprint = std::max((uv_x - uv).norm(), (uv_y - uv).norm()) * texels;
  const float lod = footprint > 1e-12f ? std::log2(footprint) : 0.0f;
  const Eigen::Vector3f albedo = SampleTexture(texture, lod, uv).cwiseProduct(material.tint);

  Eigen::Vector3f normal = w[0] * tri.v[0].normal + w[1] * tri.v[1].normal + w[2] * tri.v[2].normal;
  const SceneCamera& camera = context.camera;
  const double s = context.grid.scale, o = context.grid.offset;
  const Eigen::Vector3f ray(static_cast<float>(((x + o) / s - camera.K(0, 2)) / camera.K(0, 0)),
                            static_cast<float>(((y + o) / s - camera.K(1, 2)) / camera.K(1, 1)), 1.0f);
  // Two-sided surfaces: light the side the camera sees.
  if (normal.dot(ray) > 0) normal = -normal;
  normal.normalize();
  const float lambert = std::max(0.0f, normal.dot(context.light));
  Eigen::Vector3f colour = albedo.cwiseProduct(context.ambient + lambert * context.diffuse);
  if (material.specular > 0 && lambert > 0) {
    const Eigen::Vector3f half = (context.light - ray.normalized()).normalized();
    const float highlight = std::pow(std::max(0.0f, normal.dot(half)), material.shininess);
    colour += (material.specular * highlight) * context.diffuse;
  }
  return colour;
}

// Multisample resolve: each pixel's s x s samples are grouped by the triangle they hit, each group is shaded
// once at the centroid of its samples (textures filtered over the pixel footprint by the mip pyramid) and
// weighted by its coverage. Edges are anti-aliased by coverage, textures by filtering.
cv::Mat ShadeImage(const ShadingContext& context, const std::vector<int>& triangle_ids, int s) {
  const SceneCamera& camera = context.camera;
  const Scene& scene = context.scene;
  const float exposure = static_cast<float>(camera.exposure);
  const Eigen::Vector3f background(scene.background.z(), scene.background.y(), scene.background.x());
  cv::Mat image(camera.height, camera.width, CV_8UC3);
  const float inv_samples = 1.0f / (s * s);
  const int grid_width = context.grid.width;
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& range) {
    std::vector<int> ids(s * s);
    for (int row = range.start; row < range.end; ++row) {
      cv::Vec3b* out = image.ptr<cv::Vec3b>(row);
      for (int col = 0; col < camera.width; ++col) {
        for (int j = 0; j < s; ++j) {
          const int* source = triangle_ids.data() + static_cast<size_t>(row * s + j) * grid_width + col * s;
          std::copy(source, source + s, ids.begin() + j * s);
        }
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (int k = 0; k < s * s; ++k) {
          const int id = ids[k];
          if (id == -2) continue;  // already shaded with an earlier sample of its group
          int count = 0;
          float cx = 0, cy = 0;
          for (int m = k; m < s * s; ++m) {
            if (ids[m] != id) continue;
            ++count;
            cx += static_cast<float>(col * s + m % s);
            cy += static_cast<float>(row * s + m / s);
            ids[m] = -2;
          }
          if (id < 0) {
            sum += count * background;
          } else {
            sum += (count * exposure) * Shade(context, id, cx / count, cy / count, static_cast<float>(s));
          }
        }
        for (int c = 0; c < 3; ++c) {
          const float value = sum[c] * inv_samples * 255.0f;
          out[col][c] = static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
        }
      }
    }
  });
  return image;
}

}  // namespace

RenderOptions RenderOptions::FromScene(const SceneOptions& options) {
  RenderOptions render;
  render.supersampling = options.supersampling;
  render.noise_sigma = options.noise_sigma;
  render.blur_sigma = options.blur_sigma;
  return render;
}

RenderedView RenderView(const Scene& scene, const SceneCamera& camera) {
  return RenderView(scene, camera, RenderOptions::FromScene(scene.options));
}

RenderedView RenderView(const Scene& scene, const SceneCamera& camera, const RenderOptions& options) {
  if (camera.width <= 0 || camera.height <= 0 || !(camera.K(0, 0) > 0) || !(camera.K(1, 1) > 0)) {
    throw std::runtime_error("RenderView: camera '" + camera.name + "' has no valid size / focal length");
  }
  if (options.supersampling < 1 || options.supersampling > 8) {
    throw std::runtime_error("RenderView: supersampling must be in [1, 8], got " +
                             std::to_string(options.supersampling));
  }
  if (scene.mesh.face_materials.size() != scene.mesh.faces.size() ||
      scene.mesh.uvs.size() != scene.mesh.vertices.size() || scene.mesh.normals.size() != scene.mesh.vertices.size()) {
    throw std::runtime_error("RenderView: scene mesh attributes do not match its vertices / faces");
  }
  for (const int material : scene.mesh.face_materials) {
    if (material < 0 || material >= static_cast<int>(scene.materials.size()) || scene.materials[material].texture < 0 ||
        scene.materials[material].texture >= static_cast<int>(scene.textures.size()) ||
        !scene.textures[scene.materials[material].texture]) {
      throw std::runtime_error("RenderView: a face refers to a missing material or texture");
    }
  }
  RenderedView view;
  const std::vector<ClippedTriangle> clipped = ClipScene(scene, camera);
  // Sample buffers are reused across calls of a thread (they are tens of MB at 3x3 supersampling).
  thread_local std::vector<float> inv_depth;
  thread_local std::vector<int> ids;
  if (options.render_depth) {
    const Grid grid{camera.width, camera.height, 1.0, 0.0};
    const auto raster = SetupRaster(camera, clipped, grid);
    RasterizeGrid(raster, grid, &inv_depth, &ids);
    view.depth.create(camera.height, camera.width, CV_32F);
    view.normals.create(camera.height, camera.width, CV_32FC3);
    for (int row = 0; row < camera.height; ++row) {
      float* depth_row = view.depth.ptr<float>(row);
      cv::Vec3f* normal_row = view.normals.ptr<cv::Vec3f>(row);
      for (int col = 0; col < camera.width; ++col) {
        const size_t sample = static_cast<size_t>(row) * camera.width + col;
        const int id = ids[sample];
        if (id < 0) {
          depth_row[col] = 0.0f;
          normal_row[col] = cv::Vec3f(0, 0, 0);
          continue;
        }
        // Exact depth from the face plane (the float z-buffer only chose the face).
        const RasterTriangle& r = raster[id];
        depth_row[col] = static_cast<float>(1.0 / (r.inv_z_a * col + r.inv_z_b * row + r.inv_z_c));
        const ClippedTriangle& tri = clipped[r.clipped];
        float w[3];
        Barycentrics(r, static_cast<float>(col), static_cast<float>(row), w);
        Eigen::Vector3f normal = w[0] * tri.v[0].normal + w[1] * tri.v[1].normal + w[2] * tri.v[2].normal;
        const Eigen::Vector3f ray(static_cast<float>((col - camera.K(0, 2)) / camera.K(0, 0)),
                                  static_cast<float>((row - camera.K(1, 2)) / camera.K(1, 1)), 1.0f);
        if (normal.dot(ray) > 0) normal = -normal;
        normal.normalize();
        normal_row[col] = cv::Vec3f(normal.x(), normal.y(), normal.z());
      }
    }
  }
  if (options.render_image) {
    const int s = options.supersampling;
    const Grid grid{camera.width * s, camera.height * s, static_cast<double>(s), 0.5};
    const auto raster = SetupRaster(camera, clipped, grid);
    RasterizeGrid(raster, grid, &inv_depth, &ids);
    const ShadingContext context{scene,
                                 camera,
                                 clipped,
                                 raster,
                                 grid,
                                 (camera.R * scene.lighting.direction).normalized().cast<float>(),
                                 scene.lighting.ambient.reverse(),
                                 scene.lighting.diffuse.reverse()};
    view.image = ShadeImage(context, ids, s);
    if (options.blur_sigma > 0) cv::GaussianBlur(view.image, view.image, cv::Size(), options.blur_sigma);
    if (options.noise_sigma > 0) {
      Random random(camera.noise_seed);
      for (int row = 0; row < view.image.rows; ++row) {
        uint8_t* p = view.image.ptr<uint8_t>(row);
        for (int k = 0; k < view.image.cols * 3; ++k) {
          const double value = p[k] + random.Normal(0.0, options.noise_sigma);
          p[k] = static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
        }
      }
    }
  }
  return view;
}

}  // namespace mvs
