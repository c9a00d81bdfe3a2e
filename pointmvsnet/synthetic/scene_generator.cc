// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/scene_generator.h"

#include "pointmvsnet/synthetic/camera_paths.h"
#include "pointmvsnet/synthetic/random.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace mvs {

namespace {

// Independent random streams, so e.g. more views do not change the geometry.
enum Stream : uint64_t { kGeometry = 1, kCameras = 2, kLighting = 3, kTextures = 4, kExposure = 5, kNoise = 6 };

double Radians(double degrees) { return degrees * M_PI / 180.0; }

Eigen::Matrix3d Yaw(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

class SceneBuilder {
 public:
  SceneBuilder(Scene* scene, Random* random) : scene_(scene), random_(random) {}

  // Adds a part with its own material: texture `texture` (mod the number of textures) spanning about
  // `metres_per_photo` metres, randomly rotated, shifted and tinted.
  void Add(TriangleMesh part, int texture, double metres_per_photo) {
    Material material;
    material.texture = texture % static_cast<int>(scene_->textures.size());
    for (int c = 0; c < 3; ++c) material.tint[c] = static_cast<float>(random_->Uniform(0.85, 1.15));
    material.tint *= static_cast<float>(random_->Uniform(0.8, 1.0));
    material.specular = static_cast<float>(scene_->options.specular * random_->Uniform(0.5, 1.0));
    material.shininess = static_cast<float>(random_->Uniform(20, 80));
    part.TransformUVs(static_cast<float>(1.0 / metres_per_photo), static_cast<float>(random_->Uniform(0, 2 * M_PI)),
                      Eigen::Vector2f(static_cast<float>(random_->Uniform()), static_cast<float>(random_->Uniform())));
    scene_->materials.push_back(material);
    scene_->mesh.Append(part, static_cast<int>(scene_->materials.size()) - 1);
  }
  int RandomTexture() { return random_->UniformInt(0, static_cast<int>(scene_->textures.size()) - 1); }
  Random& random() { return *random_; }

 private:
  Scene* scene_;
  Random* random_;
};

struct Footprint {
  Eigen::Vector2d center;
  double radius;
};

// Rejection-samples a position in a disc whose footprint does not overlap earlier ones much.
bool PlaceInDisc(Random& random, double disc_radius, double radius, std::vector<Footprint>* placed,
                 Eigen::Vector2d* position) {
  for (int attempt = 0; attempt < 60; ++attempt) {
    const double r = disc_radius * std::sqrt(random.Uniform());
    const double a = random.Uniform(0, 2 * M_PI);
    const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
    bool free = true;
    for (const auto& other : *placed) {
      if ((other.center - p).norm() < 0.85 * (other.radius + radius)) free = false;
    }
    if (free) {
      placed->push_back({p, radius});
      *position = p;
      return true;
    }
  }
  return false;
}

// ---- object_ring: a cluster of objects on a ground plane, cameras around it.

Eigen::Vector3d BuildObjectRing(SceneBuilder& builder, double* camera_radius) {
  Random& random = builder.random();
  const double ground = 9.0;
  builder.Add(MakeQuad({-ground, -ground, 0}, {2 * ground, 0, 0}, {0, 2 * ground, 0}, 24, 24), 0,
              random.Uniform(1.5, 3.0));
  std::vector<Footprint> placed;
  const int num_objects = random.UniformInt(6, 10);
  for (int i = 0; i < num_objects; ++i) {
    const double kind = random.Uniform();
    Eigen::Vector2d p;
    if (kind < 0.4) {  // box, sometimes with a second one stacked on it
      const Eigen::Vector3d half(random.Uniform(0.12, 0.35), random.Uniform(0.12, 0.35), random.Uniform(0.1, 0.45));
      if (!PlaceInDisc(random, 1.2, half.head<2>().norm(), &placed, &p)) continue;
      const double yaw = random.Uniform(0, M_PI);
      builder.Add(MakeBox({p.x(), p.y(), half.z()}, half, Yaw(yaw)), builder.RandomTexture(), random.Uniform(0.4, 1.0));
      if (random.Bernoulli(0.35)) {
        const Eigen::Vector3d top(half.x() * random.Uniform(0.4, 0.8), half.y() * random.Uniform(0.4, 0.8),
                                  random.Uniform(0.08, 0.25));
        builder.Add(MakeBox({p.x(), p.y(), 2 * half.z() + top.z()}, top, Yaw(yaw + random.Uniform(-0.6, 0.6))),
                    builder.RandomTexture(), random.Uniform(0.3, 0.8));
      }
    } else if (kind < 0.65) {  // sphere, resting or raised on a pole
      const double r = random.Uniform(0.15, 0.35);
      if (!PlaceInDisc(random, 1.2, r, &placed, &p)) continue;
      const double lift = random.Bernoulli(0.3) ? random.Uniform(0.2, 0.5) : 0.0;
      builder.Add(MakeSphere({p.x(), p.y(), r + lift}, r, 32, 16), builder.RandomTexture(), random.Uniform(0.4, 1.0));
      if (lift > 0) builder.Add(MakeCylinder({p.x(), p.y(), 0}, 0.02, lift + 0.05, 10), builder.RandomTexture(), 0.5);
    } else if (kind < 0.85) {  // cylinder
      const double r = random.Uniform(0.08, 0.2);
      if (!PlaceInDisc(random, 1.2, r, &placed, &p)) continue;
      builder.Add(MakeCylinder({p.x(), p.y(), 0}, r, random.Uniform(0.3, 0.9), 24), builder.RandomTexture(),
                  random.Uniform(0.4, 1.0));
    } else {  // thin pole (thin structure)
      if (!PlaceInDisc(random, 1.3, 0.05, &placed, &p)) continue;
      builder.Add(MakeCylinder({p.x(), p.y(), 0}, random.Uniform(0.012, 0.03), random.Uniform(0.6, 1.3), 10),
                  builder.RandomTexture(), 0.5);
    }
  }
  // Occluders between the cluster and parts of the ring: a thin slab and a post.
  const int num_occluders = random.UniformInt(1, 2);
  for (int i = 0; i < num_occluders; ++i) {
    const double a = random.Uniform(0, 2 * M_PI);
    const double r = random.Uniform(1.8, 2.3);
    const Eigen::Vector3d c(r * std::cos(a), r * std::sin(a), 0);
    if (i == 0) {
      const Eigen::Vector3d half(random.Uniform(0.25, 0.45), 0.025, random.Uniform(0.35, 0.6));
      builder.Add(MakeBox(c + Eigen::Vector3d(0, 0, half.z()), half, Yaw(a + M_PI / 2 + random.Uniform(-0.4, 0.4))),
                  builder.RandomTexture(), 0.6);
    } else {
      builder.Add(MakeCylinder(c, random.Uniform(0.03, 0.06), random.Uniform(0.8, 1.5), 12), builder.RandomTexture(),
                  0.5);
    }
  }
  *camera_radius = random.Uniform(3.8, 4.4);
  return {0, 0, 0.35};
}

// ---- room: walls, floor, ceiling and furniture; cameras move inside.

struct RoomLayout {
  double width, depth, height;
};

RoomLayout BuildRoom(SceneBuilder& builder) {
  Random& random = builder.random();
  const RoomLayout room{random.Uniform(6, 9), random.Uniform(5, 8), random.Uniform(2.6, 3.2)};
  const double hx = room.width / 2, hy = room.depth / 2, h = room.height;
  builder.Add(MakeQuad({-hx, -hy, 0}, {room.width, 0, 0}, {0, room.depth, 0}, 12, 10), 0, random.Uniform(1, 2.5));
  builder.Add(MakeQuad({-hx, -hy, h}, {0, room.depth, 0}, {room.width, 0, 0}, 12, 10), 1, random.Uniform(1.5, 3));
  // Walls, normals pointing into the room.
  builder.Add(MakeQuad({-hx, -hy, 0}, {0, 0, h}, {room.width, 0, 0}, 6, 12), 2, random.Uniform(1.5, 3));
  builder.Add(MakeQuad({hx, hy, 0}, {0, 0, h}, {-room.width, 0, 0}, 6, 12), 3, random.Uniform(1.5, 3));
  builder.Add(MakeQuad({-hx, hy, 0}, {0, 0, h}, {0, -room.depth, 0}, 6, 10), 4, random.Uniform(1.5, 3));
  builder.Add(MakeQuad({hx, -hy, 0}, {0, 0, h}, {0, room.depth, 0}, 6, 10), 5, random.Uniform(1.5, 3));
  // Cabinets and shelves against the walls.
  const int num_cabinets = random.UniformInt(3, 5);
  for (int i = 0; i < num_cabinets; ++i) {
    const int wall = random.UniformInt(0, 3);
    const Eigen::Vector3d half(random.Uniform(0.3, 0.8), random.Uniform(0.2, 0.3), random.Uniform(0.4, 1.0));
    const double along = random.Uniform(-0.6, 0.6);
    Eigen::Vector3d c;
    double yaw = 0;
    switch (wall) {
      case 0:
        c = {along * hx, -hy + half.y(), half.z()};
        break;
      case 1:
        c = {along * hx, hy - half.y(), half.z()};
        break;
      case 2:
        c = {-hx + half.y(), along * hy, half.z()};
        yaw = M_PI / 2;
        break;
      default:
        c = {hx - half.y(), along * hy, half.z()};
        yaw = M_PI / 2;
        break;
    }
    builder.Add(MakeBox(c, half, Yaw(yaw)), builder.RandomTexture(), random.Uniform(0.5, 1.2));
  }
  // Pictures on the walls: thin slabs with their own photos.
  const int num_pictures = random.UniformInt(3, 6);
  for (int i = 0; i < num_pictures; ++i) {
    const int wall = random.UniformInt(0, 3);
    const Eigen::Vector3d half(random.Uniform(0.3, 0.7), 0.02, random.Uniform(0.25, 0.5));
    const double along = random.Uniform(-0.7, 0.7);
    const double z = random.Uniform(1.3, h - 0.6);
    Eigen::Vector3d c;
    double yaw = 0;
    switch (wall) {
      case 0:
        c = {along * hx, -hy + 0.03, z};
        break;
      case 1:
        c = {along * hx, hy - 0.03, z};
        break;
      case 2:
        c = {-hx + 0.03, along * hy, z};
        yaw = M_PI / 2;
        break;
      default:
        c = {hx - 0.03, along * hy, z};
        yaw = M_PI / 2;
        break;
    }
    builder.Add(MakeBox(c, half, Yaw(yaw)), builder.RandomTexture(), 2 * half.x());
  }
  // Tables (thin legs) and round objects between the camera path and the walls.
  const int num_tables = random.UniformInt(1, 3);
  for (int i = 0; i < num_tables; ++i) {
    const double a = random.Uniform(0, 2 * M_PI);
    const double x = std::cos(a) * random.Uniform(0.5, 0.7) * hx;
    const double y = std::sin(a) * random.Uniform(0.5, 0.7) * hy;
    const Eigen::Vector3d top(random.Uniform(0.35, 0.7), random.Uniform(0.3, 0.45), 0.025);
    const double yaw = random.Uniform(0, M_PI);
    const double table_height = random.Uniform(0.7, 0.8);
    const int texture = builder.RandomTexture();
    builder.Add(MakeBox({x, y, table_height - top.z()}, top, Yaw(yaw)), texture, 0.8);
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d offset((leg & 1 ? 1 : -1) * (top.x() - 0.05), (leg & 2 ? 1 : -1) * (top.y() - 0.05), 0);
      const Eigen::Vector3d base = Eigen::Vector3d(x, y, 0) + Yaw(yaw) * offset;
      builder.Add(MakeBox(base + Eigen::Vector3d(0, 0, (table_height - 0.05) / 2),
                          {0.02, 0.02, (table_height - 0.05) / 2}, Yaw(yaw)),
                  texture, 0.5);
    }
    if (random.Bernoulli(0.7)) {
      const double r = random.Uniform(0.08, 0.18);
      builder.Add(MakeSphere({x, y, table_height + r}, r, 24, 12), builder.RandomTexture(), 0.4);
    }
  }
  if (random.Bernoulli(0.6)) {  // a pillar
    const double a = random.Uniform(0, 2 * M_PI);
    builder.Add(MakeCylinder({std::cos(a) * 0.55 * hx, std::sin(a) * 0.55 * hy, 0}, random.Uniform(0.1, 0.2), h, 20),
                builder.RandomTexture(), 0.8);
  }
  return room;
}

// ---- facade: a building front with windows, balconies and pillars.

struct FacadeLayout {
  double width, height;
};

FacadeLayout BuildFacade(SceneBuilder& builder) {
  Random& random = builder.random();
  const FacadeLayout facade{random.Uniform(12, 20), random.Uniform(7, 12)};
  const double hw = facade.width / 2;
  // Street (ground) in front, the wall at y = 0 facing -y, and side wings set back.
  builder.Add(MakeQuad({-hw - 10, -25, 0}, {facade.width + 20, 0, 0}, {0, 27, 0}, 16, 16), 0, random.Uniform(2, 4));
  builder.Add(MakeQuad({-hw, 0, 0}, {0, 0, facade.height}, {facade.width, 0, 0}, 8, 12), 1, random.Uniform(2, 5));
  for (int side = -1; side <= 1; side += 2) {
    const double wing_width = random.Uniform(4, 8);
    const double wing_height = random.Uniform(0.5, 1.3) * facade.height;
    const double setback = random.Uniform(-2, 3);
    const double x = side * (hw + wing_width / 2);
    builder.Add(MakeBox({x, setback + 5, wing_height / 2}, {wing_width / 2, 5, wing_height / 2}), 2 + (side > 0),
                random.Uniform(2, 5));
  }
  const int rows = random.UniformInt(2, 4);
  const int cols = random.UniformInt(3, 6);
  const double cell_w = facade.width / cols, cell_h = (facade.height - 1.0) / rows;
  const int window_texture = builder.RandomTexture();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = -hw + (c + 0.5) * cell_w;
      const double z = 1.0 + (r + 0.5) * cell_h;
      const Eigen::Vector3d half(cell_w * random.Uniform(0.2, 0.3), random.Uniform(0.04, 0.12),
                                 cell_h * random.Uniform(0.25, 0.35));
      builder.Add(MakeBox({x, -half.y(), z}, half), window_texture, random.Uniform(0.8, 2));
      // Sill.
      builder.Add(MakeBox({x, -0.12, z - half.z() - 0.04}, {half.x() * 1.15, 0.12, 0.04}), builder.RandomTexture(),
                  1.0);
      if (r > 0 && random.Bernoulli(0.3)) {  // balcony: slab with a railing of thin bars
        const double depth = random.Uniform(0.8, 1.2);
        const double slab_z = z - half.z() - 0.15;
        builder.Add(MakeBox({x, -depth / 2, slab_z}, {half.x() * 1.6, depth / 2, 0.08}), builder.RandomTexture(), 1.5);
        const int bars = 7;
        for (int b = 0; b < bars; ++b) {
          const double bx = x - half.x() * 1.5 + b * (3.0 * half.x() / (bars - 1));
          builder.Add(MakeCylinder({bx, -depth + 0.05, slab_z + 0.08}, 0.015, 0.9, 8), builder.RandomTexture(), 0.5);
        }
        builder.Add(MakeBox({x, -depth + 0.05, slab_z + 1.0}, {half.x() * 1.55, 0.03, 0.03}), builder.RandomTexture(),
                    0.5);
      }
    }
  }
  // Pillars in front of the ground floor and lamp posts along the street.
  const int pillars = random.UniformInt(0, 4);
  for (int i = 0; i < pillars; ++i) {
    const double x = -hw + (i + 0.5) * facade.width / std::max(1, pillars);
    builder.Add(MakeCylinder({x, -1.2, 0}, random.Uniform(0.18, 0.3), random.Uniform(2.5, 4), 20),
                builder.RandomTexture(), 1.0);
  }
  const int posts = random.UniformInt(1, 3);
  for (int i = 0; i < posts; ++i) {
    builder.Add(MakeCylinder({random.Uniform(-hw, hw), random.Uniform(-5, -3.5), 0}, 0.05, random.Uniform(3, 4.5), 10),
                builder.RandomTexture(), 0.7);
  }
  return facade;
}

// ---- terrain: a height field with rocks and trees.

struct Wave {
  double kx, ky, phase, amplitude;
};

std::function<double(double, double)> RandomHeight(Random& random) {
  std::vector<Wave> waves;
  const double base_amplitude = random.Uniform(6, 14);
  for (int i = 0; i < 7; ++i) {
    const double wavelength = random.Uniform(40, 220) / (1 + 0.5 * i);
    const double angle = random.Uniform(0, 2 * M_PI);
    waves.push_back({2 * M_PI / wavelength * std::cos(angle), 2 * M_PI / wavelength * std::sin(angle),
                     random.Uniform(0, 2 * M_PI), base_amplitude / (1 + i) * random.Uniform(0.5, 1.0)});
  }
  return [waves](double x, double y) {
    double z = 0;
    for (const auto& w : waves) z += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
    return z;
  };
}

std::function<double(double, double)> BuildTerrain(SceneBuilder& builder, double half_size) {
  Random& random = builder.random();
  const auto height = RandomHeight(random);
  builder.Add(MakeHeightField(height, -half_size, half_size, -half_size, half_size, 80, 80), 0, random.Uniform(8, 20));
  const int rocks = random.UniformInt(20, 35);
  for (int i = 0; i < rocks; ++i) {
    const double x = random.Uniform(-0.45, 0.45) * half_size, y = random.Uniform(-0.45, 0.45) * half_size;
    const double r = random.Uniform(1, 4);
    builder.Add(MakeSphere({x, y, height(x, y) + 0.3 * r}, r, 12, 6), builder.RandomTexture(), random.Uniform(2, 5));
  }
  const int trees = random.UniformInt(30, 50);
  for (int i = 0; i < trees; ++i) {
    const double x = random.Uniform(-0.45, 0.45) * half_size, y = random.Uniform(-0.45, 0.45) * half_size;
    const double trunk = random.Uniform(3, 6);
    const double z = height(x, y) - 0.5;
    builder.Add(MakeCylinder({x, y, z}, random.Uniform(0.15, 0.35), trunk, 8), builder.RandomTexture(), 1.5);
    builder.Add(MakeSphere({x, y, z + trunk + 1}, random.Uniform(1.5, 3), 12, 6), builder.RandomTexture(), 2.5);
  }
  return height;
}

// ---- cameras

std::vector<CameraPose> FreeOrbit(int count, const Eigen::Vector3d& target, double radius, Random& random) {
  // Smooth random walk around the target: azimuth advances, radius and elevation wander.
  const int waypoints = std::max(4, count / 3);
  std::vector<Eigen::Vector3d> centers, targets;
  double azimuth = random.Uniform(0, 2 * M_PI);
  for (int i = 0; i < waypoints; ++i) {
    const double elevation = Radians(random.Uniform(15, 55));
    const double r = radius * random.Uniform(0.8, 1.25);
    centers.push_back(target + r * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                                   std::cos(elevation) * std::sin(azimuth), std::sin(elevation)));
    targets.push_back(target +
                      Eigen::Vector3d(random.Uniform(-0.3, 0.3), random.Uniform(-0.3, 0.3), random.Uniform(-0.2, 0.2)));
    azimuth += Radians(random.Uniform(20, 60));
  }
  return SplinePoses(count, centers, targets, false);
}

std::vector<CameraPose> RoomPath(int count, const RoomLayout& room, Random& random) {
  const int waypoints = 8;
  std::vector<Eigen::Vector3d> centers, targets;
  const double phase = random.Uniform(0, 2 * M_PI);
  for (int i = 0; i < waypoints; ++i) {
    const double a = phase + 2 * M_PI * i / waypoints;
    const Eigen::Vector3d c(std::cos(a) * 0.22 * room.width * random.Uniform(0.8, 1.1),
                            std::sin(a) * 0.22 * room.depth * random.Uniform(0.8, 1.1), random.Uniform(1.3, 1.8));
    // Look outwards, turned a little, slightly down.
    const double look = a + random.Uniform(-0.5, 0.5);
    const Eigen::Vector3d dir(std::cos(look), std::sin(look), random.Uniform(-0.35, -0.05));
    centers.push_back(c);
    targets.push_back(c + 2.0 * dir);
  }
  return SplinePoses(count, centers, targets, true);
}

std::vector<CameraPose> StreetPath(int count, const FacadeLayout& facade, Random& random) {
  const int waypoints = 5;
  std::vector<Eigen::Vector3d> centers, targets;
  for (int i = 0; i < waypoints; ++i) {
    const double f = static_cast<double>(i) / (waypoints - 1);
    const double x = (f - 0.5) * 0.8 * facade.width;
    centers.emplace_back(x, -random.Uniform(8, 12), random.Uniform(1.4, 2.5));
    targets.emplace_back(x + random.Uniform(-2, 2), 0, random.Uniform(0.3, 0.5) * facade.height);
  }
  return SplinePoses(count, centers, targets, false);
}

std::vector<CameraPose> FlightPath(int count, const std::function<double(double, double)>& height, double half_size,
                                   Random& random) {
  const int waypoints = 6;
  std::vector<Eigen::Vector3d> centers, targets;
  const double heading = random.Uniform(0, 2 * M_PI);
  const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
  const Eigen::Vector2d side(-forward.y(), forward.x());
  for (int i = 0; i < waypoints; ++i) {
    const double f = static_cast<double>(i) / (waypoints - 1);
    const Eigen::Vector2d p = forward * (f - 0.5) * 0.6 * half_size + side * random.Uniform(-0.1, 0.1) * half_size;
    const double altitude = height(p.x(), p.y()) + random.Uniform(30, 50);
    const Eigen::Vector2d look = p + forward * random.Uniform(45, 75) + side * random.Uniform(-15, 15);
    centers.emplace_back(p.x(), p.y(), altitude);
    targets.emplace_back(look.x(), look.y(), height(look.x(), look.y()));
  }
  return SplinePoses(count, centers, targets, false);
}

std::string ViewName(int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  return name;
}

}  // namespace

std::vector<std::string> TextureDirsFromList(const std::string& list) {
  if (list.empty()) return DefaultTextureDirs();
  std::vector<std::string> dirs;
  std::stringstream stream(list);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty()) dirs.push_back(item);
  }
  if (dirs.empty()) throw std::runtime_error("Scene options: texture_dirs '" + list + "' names no folder");
  return dirs;
}

Scene GenerateScene(const SceneOptions& options) {
  options.Check();
  const TextureLibrary library(TextureDirsFromList(options.texture_dirs), options.max_texture_size);
  return GenerateScene(options, library);
}

Scene GenerateScene(const SceneOptions& options, const TextureLibrary& library) {
  options.Check();
  return GenerateScene(options, library.Pick(TextureSplitFromName(options.texture_split), options.num_textures,
                                             MixSeed(options.seed, kTextures)));
}

Scene GenerateScene(const SceneOptions& options, const std::vector<std::shared_ptr<const Texture>>& textures) {
  options.Check();
  if (textures.empty()) throw std::runtime_error("GenerateScene: no textures given");
  for (const auto& texture : textures) {
    if (!texture || texture->levels.empty()) throw std::runtime_error("GenerateScene: a given texture is empty");
  }
  Scene scene;
  scene.options = options;
  scene.textures = textures;
  // Texture 0 goes on the largest surface (ground, floor, street, terrain): make it the most detailed one, so
  // SIFT and stereo find plenty to match.
  const auto richest = std::max_element(scene.textures.begin(), scene.textures.end(),
                                        [](const auto& a, const auto& b) { return a->detail < b->detail; });
  std::rotate(scene.textures.begin(), richest, richest + 1);

  Random lighting_random(MixSeed(options.seed, kLighting));
  const double light_azimuth = lighting_random.Uniform(0, 2 * M_PI);
  const double light_elevation = Radians(lighting_random.Uniform(25, 75));
  scene.lighting.direction =
      Eigen::Vector3d(std::cos(light_elevation) * std::cos(light_azimuth),
                      std::cos(light_elevation) * std::sin(light_azimuth), std::sin(light_elevation));
  // Ambient + diffuse stays near 1 so bright photos do not clip (clipped areas have nothing to match).
  const float ambient = static_cast<float>(lighting_random.Uniform(0.3, 0.45));
  const float diffuse = static_cast<float>(lighting_random.Uniform(0.8, 1.0)) - ambient;
  const Eigen::Vector3f warmth(static_cast<float>(lighting_random.Uniform(0.95, 1.05)), 1.0f,
                               static_cast<float>(lighting_random.Uniform(0.9, 1.05)));
  scene.lighting.ambient = Eigen::Vector3f::Constant(ambient);
  scene.lighting.diffuse = diffuse * warmth;
  scene.background = Eigen::Vector3f(static_cast<float>(lighting_random.Uniform(0.4, 0.7)),
                                     static_cast<float>(lighting_random.Uniform(0.5, 0.75)),
                                     static_cast<float>(lighting_random.Uniform(0.6, 0.9)));

  Random geometry_random(MixSeed(options.seed, kGeometry));
  Random camera_random(MixSeed(options.seed, kCameras));
  SceneBuilder builder(&scene, &geometry_random);
  std::vector<CameraPose> poses;
  const int n = options.num_views;
  if (options.kind == "object_ring") {
    double radius = 4.0;
    const Eigen::Vector3d target = BuildObjectRing(builder, &radius);
    if (options.trajectory == "hemisphere") {
      poses = HemispherePoses(n, target, radius, 15, 65, camera_random);
    } else if (options.trajectory == "free") {
      poses = FreeOrbit(n, target, radius, camera_random);
    } else {
      poses = RingPoses(n, target, radius, 30, 10, options.ring_arc_deg, camera_random);
    }
  } else if (options.kind == "room") {
    const RoomLayout room = BuildRoom(builder);
    poses = RoomPath(n, room, camera_random);
  } else if (options.kind == "facade") {
    // Sun on the street side, so the front is lit.
    scene.lighting.direction.y() = -std::abs(scene.lighting.direction.y()) - 0.3;
    scene.lighting.direction.normalize();
    const FacadeLayout facade = BuildFacade(builder);
    poses = StreetPath(n, facade, camera_random);
  } else {
    const double half_size = 250;
    const auto height = BuildTerrain(builder, half_size);
    poses = FlightPath(n, height, half_size, camera_random);
  }

  Random exposure_random(MixSeed(options.seed, kExposure));
  const double focal = 0.5 * options.width / std::tan(0.5 * Radians(options.fov_deg));
  for (int i = 0; i < n; ++i) {
    SceneCamera camera = SceneCamera::LookAt(poses[i].center, poses[i].target);
    camera.name = ViewName(i);
    camera.width = options.width;
    camera.height = options.height;
    camera.K(0, 0) = camera.K(1, 1) = focal;
    camera.K(0, 2) = 0.5 * options.width;
    camera.K(1, 2) = 0.5 * options.height;
    camera.exposure = 1.0 + exposure_random.Uniform(-options.exposure_variation, options.exposure_variation);
    camera.noise_seed = MixSeed(MixSeed(options.seed, kNoise), static_cast<uint64_t>(i));
    scene.cameras.push_back(camera);
  }
  return scene;
}

}  // namespace mvs
