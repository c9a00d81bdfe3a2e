// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/ply.h"

#include "colmap_plugin/formats/workspace.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mvs {

void PlyData::Check(const std::string& source) const {
  if (!normals.empty() && normals.size() != vertices.size()) {
    throw std::runtime_error(source + ": " + std::to_string(normals.size()) + " normals for " +
                             std::to_string(vertices.size()) + " vertices");
  }
  if (!colors.empty() && colors.size() != vertices.size()) {
    throw std::runtime_error(source + ": " + std::to_string(colors.size()) + " colors for " +
                             std::to_string(vertices.size()) + " vertices");
  }
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (faces[f][k] < 0 || static_cast<size_t>(faces[f][k]) >= vertices.size()) {
        throw std::runtime_error(source + ": face " + std::to_string(f) + " refers to vertex " +
                                 std::to_string(faces[f][k]) + " of " + std::to_string(vertices.size()));
      }
    }
  }
}

namespace {

enum class Format { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct Property {
  std::string name;
  Type type = Type::kFloat32;
  bool is_list = false;
  Type count_type = Type::kUint8;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  size_t data_offset = 0;
};

Type ParseType(const std::string& name, const std::string& path) {
  if (name == "char" || name == "int8") return Type::kInt8;
  if (name == "uchar" || name == "uint8") return Type::kUint8;
  if (name == "short" || name == "int16") return Type::kInt16;
  if (name == "ushort" || name == "uint16") return Type::kUint16;
  if (name == "int" || name == "int32") return Type::kInt32;
  if (name == "uint" || name == "uint32") return Type::kUint32;
  if (name == "float" || name == "float32") return Type::kFloat32;
  if (name == "double" || name == "float64") return Type::kFloat64;
  throw std::runtime_error(path + ": unknown PLY property type '" + name + "'");
}

size_t TypeSize(Type type) {
  switch (type) {
    case Type::kInt8:
    case Type::kUint8:
      return 1;
    case Type::kInt16:
    case Type::kUint16:
      return 2;
    case Type::kInt32:
    case Type::kUint32:
    case Type::kFloat32:
      return 4;
    case Type::kFloat64:
      return 8;
  }
  return 0;
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot open the PLY file");
  std::ostringstream bytes;
  bytes << file.rdbuf();
  return bytes.str();
}

// Parses the header from `bytes` (which may hold only the beginning of the file).
Header ParseHeader(const std::string& bytes, const std::string& path) {
  Header header;
  size_t pos = 0;
  bool saw_format = false;
  int line_number = 0;
  while (true) {
    const size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) throw std::runtime_error(path + ": PLY header has no end_header line");
    std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream tokens(line);
    std::string keyword;
    tokens >> keyword;
    const auto bad = [&](const std::string& what) {
      return std::runtime_error(path + ": PLY header line " + std::to_string(line_number) + ": " + what + " ('" + line +
                                "')");
    };
    if (line_number == 1) {
      if (keyword != "ply") throw std::runtime_error(path + ": not a PLY file (no 'ply' magic)");
      continue;
    }
    if (keyword == "end_header") break;
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      std::string format;
      tokens >> format;
      if (format == "ascii") {
        header.format = Format::kAscii;
      } else if (format == "binary_little_endian") {
        header.format = Format::kBinaryLittleEndian;
      } else if (format == "binary_big_endian") {
        header.format = Format::kBinaryBigEndian;
      } else {
        throw bad("unknown format");
      }
      saw_format = true;
    } else if (keyword == "element") {
      Element element;
      long long count = -1;
      tokens >> element.name >> count;
      if (!tokens || element.name.empty() || count < 0) throw bad("malformed element");
      element.count = static_cast<size_t>(count);
      header.elements.push_back(element);
    } else if (keyword == "property") {
      if (header.elements.empty()) throw bad("property before any element");
      Property property;
      std::string type;
      tokens >> type;
      if (type == "list") {
        std::string count_type, item_type;
        tokens >> count_type >> item_type >> property.name;
        property.is_list = true;
        property.count_type = ParseType(count_type, path);
        property.type = ParseType(item_type, path);
      } else {
        property.type = ParseType(type, path);
        tokens >> property.name;
      }
      if (property.name.empty()) throw bad("property without a name");
      header.elements.back().properties.push_back(property);
    } else {
      throw bad("unknown keyword");
    }
  }
  if (!saw_format) throw std::runtime_error(path + ": PLY header has no format line");
  header.data_offset = pos;
  return header;
}

// Reads values one at a time from the data section, in either encoding.
class ValueReader {
 public:
  ValueReader(const std::string& bytes, size_t offset, Format format, const std::string& path)
      : bytes_(bytes), pos_(offset), format_(format), path_(path) {}

  double Read(Type type) {
    if (format_ == Format::kAscii) return ReadAscii();
    const size_t size = TypeSize(type);
    if (pos_ + size > bytes_.size()) {
      throw std::runtime_error(path_ + ": PLY data is truncated (file has " + std::to_string(bytes_.size()) +
                               " bytes)");
    }
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, size);
    pos_ += size;
    if (format_ == Format::kBinaryBigEndian) std::reverse(raw, raw + size);  // this code runs little-endian
    switch (type) {
      case Type::kInt8: {
        int8_t v;
        std::memcpy(&v, raw, 1);
        return v;
      }
      case Type::kUint8: {
        uint8_t v;
        std::memcpy(&v, raw, 1);
        return v;
      }
      case Type::kInt16: {
        int16_t v;
        std::memcpy(&v, raw, 2);
        return v;
      }
      case Type::kUint16: {
        uint16_t v;
        std::memcpy(&v, raw, 2);
        return v;
      }
      case Type::kInt32: {
        int32_t v;
        std::memcpy(&v, raw, 4);
        return v;
      }
      case Type::kUint32: {
        uint32_t v;
        std::memcpy(&v, raw, 4);
        return v;
      }
      case Type::kFloat32: {
        float v;
        std::memcpy(&v, raw, 4);
        return v;
      }
      case Type::kFloat64: {
        double v;
        std::memcpy(&v, raw, 8);
        return v;
      }
    }
    return 0.0;
  }

  size_t remaining() const { return bytes_.size() - pos_; }
  // Bytes one item of `element` takes at least: a binary item its fixed-size values and list counts, an ascii
  // item one character per value.
  size_t MinItemBytes(const Element& element) const {
    size_t bytes = 0;
    for (const Property& property : element.properties) {
      bytes += format_ == Format::kAscii ? 1 : TypeSize(property.is_list ? property.count_type : property.type);
    }
    return bytes;
  }

 private:
  double ReadAscii() {
    while (pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_]))) ++pos_;
    if (pos_ >= bytes_.size()) throw std::runtime_error(path_ + ": PLY data is truncated (ascii)");
    const char* begin = bytes_.data() + pos_;
    char* end = nullptr;
    const double value = std::strtod(begin, &end);
    if (end == begin) {
      throw std::runtime_error(path_ + ": PLY ascii data: cannot parse a number at byte " + std::to_string(pos_));
    }
    pos_ += static_cast<size_t>(end - begin);
    return value;
  }

  const std::string& bytes_;
  size_t pos_;
  Format format_;
  const std::string& path_;
};

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(15);  // 4026531840, 1e+300
  out << value;
  return out.str();
}

int FindProperty(const Element& element, std::initializer_list<const char*> names) {
  for (size_t i = 0; i < element.properties.size(); ++i) {
    for (const char* name : names) {
      if (element.properties[i].name == name) return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace

PlyData ReadPly(const std::string& path) { return ParsePly(ReadFileBytes(path), path); }

PlyData ParsePly(const std::string& bytes, const std::string& path) {
  const Header header = ParseHeader(bytes, path);
  ValueReader reader(bytes, header.data_offset, header.format, path);
  PlyData data;
  bool saw_vertex = false;
  for (const Element& element : header.elements) {
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    // A count the rest of the file cannot hold is an error here, before anything is reserved for it.
    const size_t min_item_bytes = reader.MinItemBytes(element);
    if (min_item_bytes > 0 && element.count > reader.remaining() / min_item_bytes) {
      throw std::runtime_error(path + ": PLY data is truncated: the header declares " + std::to_string(element.count) +
                               " " + element.name + " elements of at least " + std::to_string(min_item_bytes) +
                               " bytes, but only " + std::to_string(reader.remaining()) + " bytes follow");
    }
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ir = -1, ig = -1, ib = -1, ifaces = -1;
    if (is_vertex) {
      saw_vertex = true;
      ix = FindProperty(element, {"x"});
      iy = FindProperty(element, {"y"});
      iz = FindProperty(element, {"z"});
      if (ix < 0 || iy < 0 || iz < 0) throw std::runtime_error(path + ": PLY vertex element lacks x, y or z");
      inx = FindProperty(element, {"nx"});
      iny = FindProperty(element, {"ny"});
      inz = FindProperty(element, {"nz"});
      ir = FindProperty(element, {"red", "diffuse_red", "r"});
      ig = FindProperty(element, {"green", "diffuse_green", "g"});
      ib = FindProperty(element, {"blue", "diffuse_blue", "b"});
      data.vertices.reserve(element.count);
      if (inx >= 0 && iny >= 0 && inz >= 0) data.normals.reserve(element.count);
      if (ir >= 0 && ig >= 0 && ib >= 0) data.colors.reserve(element.count);
    }
    if (is_face) ifaces = FindProperty(element, {"vertex_indices", "vertex_index"});
    std::vector<double> values(element.properties.size());
    std::vector<int> polygon;
    // An element without properties has no data, however many items it declares.
    const size_t num_items = element.properties.empty() ? 0 : element.count;
    for (size_t item = 0; item < num_items; ++item) {
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const Property& property = element.properties[p];
        if (!property.is_list) {
          values[p] = reader.Read(property.type);
          continue;
        }
        const double count = reader.Read(property.count_type);
        if (!(count >= 0) || count != std::floor(count)) {
          throw std::runtime_error(path + ": PLY " + element.name + " " + std::to_string(item) + ": bad list length");
        }
        if (count > static_cast<double>(reader.remaining())) {  // each entry takes at least one byte
          throw std::runtime_error(path + ": PLY data is truncated: " + element.name + " " + std::to_string(item) +
                                   " has a list of " + FormatNumber(count) + " entries, but only " +
                                   std::to_string(reader.remaining()) + " bytes follow");
        }
        const bool keep = static_cast<int>(p) == ifaces;
        if (keep) polygon.clear();
        for (size_t k = 0; k < static_cast<size_t>(count); ++k) {
          const double value = reader.Read(property.type);
          if (!keep) continue;
          // Checked before the conversion: a double outside int's range does not convert (undefined behaviour).
          if (!(value >= std::numeric_limits<int>::min() && value <= std::numeric_limits<int>::max()) ||
              value != std::floor(value)) {
            throw std::runtime_error(path + ": PLY face " + std::to_string(item) + " has a bad vertex index " +
                                     FormatNumber(value));
          }
          polygon.push_back(static_cast<int>(value));
        }
      }
      if (is_vertex) {
        data.vertices.emplace_back(values[ix], values[iy], values[iz]);
        if (inx >= 0 && iny >= 0 && inz >= 0) data.normals.emplace_back(values[inx], values[iny], values[inz]);
        if (ir >= 0 && ig >= 0 && ib >= 0) {
          const bool is_float =
              element.properties[ir].type == Type::kFloat32 || element.properties[ir].type == Type::kFloat64;
          const auto channel = [&](int index) {
            const double v = is_float ? values[index] * 255.0 : values[index];
            return static_cast<uint8_t>(std::isfinite(v) ? std::lround(std::clamp(v, 0.0, 255.0)) : 0);
          };
          data.colors.push_back({channel(ir), channel(ig), channel(ib)});
        }
      } else if (is_face && ifaces >= 0) {
        if (polygon.size() < 3) {
          throw std::runtime_error(path + ": PLY face " + std::to_string(item) + " has " +
                                   std::to_string(polygon.size()) + " vertices");
        }
        for (size_t k = 1; k + 1 < polygon.size(); ++k) data.faces.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
      }
    }
  }
  if (!saw_vertex) throw std::runtime_error(path + ": PLY file has no vertex element");
  data.Check(path);
  return data;
}

size_t ReadPlyVertexCount(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot open the PLY file");
  std::string head(64 * 1024, '\0');
  file.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(file.gcount()));
  for (const Element& element : ParseHeader(head, path).elements) {
    if (element.name == "vertex") return element.count;
  }
  throw std::runtime_error(path + ": PLY file has no vertex element");
}

namespace {

template <typename T>
void Append(std::string* bytes, T value) {
  bytes->append(reinterpret_cast<const char*>(&value), sizeof(T));  // little-endian hosts only
}

}  // namespace

void WritePly(const std::string& path, const PlyData& data) {
  data.Check(path);
  const bool has_normals = !data.normals.empty();
  const bool has_colors = !data.colors.empty();
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\nelement vertex " << data.vertices.size() << "\n"
         << "property float x\nproperty float y\nproperty float z\n";
  if (has_normals) header << "property float nx\nproperty float ny\nproperty float nz\n";
  if (has_colors) header << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!data.faces.empty())
    header << "element face " << data.faces.size() << "\nproperty list uchar int vertex_indices\n";
  header << "end_header\n";
  std::string bytes = header.str();
  const size_t vertex_size = 12 + (has_normals ? 12 : 0) + (has_colors ? 3 : 0);
  bytes.reserve(bytes.size() + data.vertices.size() * vertex_size + data.faces.size() * 13);
  for (size_t i = 0; i < data.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) Append<float>(&bytes, data.vertices[i][k]);
    if (has_normals) {
      for (int k = 0; k < 3; ++k) Append<float>(&bytes, data.normals[i][k]);
    }
    if (has_colors) {
      for (int k = 0; k < 3; ++k) Append<uint8_t>(&bytes, data.colors[i][k]);
    }
  }
  for (const Eigen::Vector3i& face : data.faces) {
    Append<uint8_t>(&bytes, 3);
    for (int k = 0; k < 3; ++k) Append<int32_t>(&bytes, face[k]);
  }
  WriteFileAtomically(path, bytes);
}

}  // namespace mvs
