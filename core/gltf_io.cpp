// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/gltf_io.h"

#include <tiny_gltf.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

std::string Lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Keeps an image's encoded bytes as they are (PNG, JPEG): they are decoded by OpenCV when a
// texture is asked for, at their own depth (tinygltf's default loader makes 16-bit PNGs 8-bit).
bool KeepEncodedImage(tinygltf::Image* image,
                      const int,
                      std::string*,
                      std::string*,
                      int,
                      int,
                      const unsigned char* bytes,
                      int size,
                      void*) {
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

tinygltf::Model ReadModel(const std::string& path) {
  std::error_code exists_error;
  if (!fs::exists(path, exists_error)) throw MissingFileError(path + ": no such file");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&KeepEncodedImage, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  const bool binary = Lowercase(fs::path(path).extension().string()) == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                         : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  if (!ok) {
    while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
    Fail(path, "not a readable glTF 2.0 file: " + (error.empty() ? warning : error));
  }
  return model;
}

// The elements of an accessor as doubles, checked against its buffer view and buffer.
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model,
                 int index,
                 const std::string& path,
                 const std::string& what)
      : path_(path), what_(what + " (accessor " + std::to_string(index) + ")") {
    if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
      Fail(path, what + ": accessor " + std::to_string(index) + " does not exist");
    }
    accessor_ = &model.accessors[static_cast<std::size_t>(index)];
    if (accessor_->sparse.isSparse) Fail(path, what_ + ": sparse accessors are not supported");
    if (accessor_->bufferView < 0 ||
        accessor_->bufferView >= static_cast<int>(model.bufferViews.size())) {
      Fail(path, what_ + ": no buffer view");
    }
    const tinygltf::BufferView& view =
        model.bufferViews[static_cast<std::size_t>(accessor_->bufferView)];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) {
      Fail(path, what_ + ": its buffer view names no buffer");
    }
    const std::vector<unsigned char>& data =
        model.buffers[static_cast<std::size_t>(view.buffer)].data;
    components_ = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(accessor_->type));
    component_bytes_ =
        tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(accessor_->componentType));
    stride_ = accessor_->ByteStride(view);
    if (components_ <= 0 || component_bytes_ <= 0 || stride_ <= 0) {
      Fail(path, what_ + ": bad type, component type or byte stride");
    }
    const std::size_t begin = view.byteOffset + accessor_->byteOffset;
    const std::size_t element = static_cast<std::size_t>(components_ * component_bytes_);
    const std::size_t needed =
        accessor_->count == 0
            ? 0
            : (accessor_->count - 1) * static_cast<std::size_t>(stride_) + element;
    if (accessor_->byteOffset + needed > view.byteLength ||
        view.byteOffset + view.byteLength > data.size()) {
      Fail(path,
           what_ + ": " + std::to_string(accessor_->count) +
               " elements run past the end of its buffer");
    }
    base_ = data.data() + begin;
  }

  std::size_t count() const { return accessor_->count; }
  int components() const { return components_; }
  int component_type() const { return accessor_->componentType; }

  // Component c of element i; normalised integers in [0, 1] when the accessor says so.
  double Get(std::size_t i, int c) const {
    const unsigned char* p = base_ + i * static_cast<std::size_t>(stride_) +
                             static_cast<std::size_t>(c * component_bytes_);
    const auto load = [p](auto value) {
      std::memcpy(&value, p, sizeof(value));
      return value;
    };
    switch (accessor_->componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return load(float{});
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return Scaled(load(std::uint8_t{}), 255.0);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return Scaled(load(std::uint16_t{}), 65535.0);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return static_cast<double>(load(std::uint32_t{}));
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        return Scaled(load(std::int8_t{}), 127.0);
      case TINYGLTF_COMPONENT_TYPE_SHORT:
        return Scaled(load(std::int16_t{}), 32767.0);
      default:
        Fail(path_,
             what_ + ": component type " + std::to_string(accessor_->componentType) +
                 " is not supported");
    }
  }

 private:
  double Scaled(double value, double full) const {
    return accessor_->normalized ? std::max(-1.0, value / full) : value;
  }

  std::string path_, what_;
  const tinygltf::Accessor* accessor_ = nullptr;
  const unsigned char* base_ = nullptr;
  int components_ = 0, component_bytes_ = 0, stride_ = 0;
};

// A node's own transform: its matrix (column-major), or T · R · S.
Eigen::Affine3d NodeTransform(const tinygltf::Node& node, const std::string& path) {
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.matrix.size() == 16) {
    Eigen::Matrix4d m;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[static_cast<std::size_t>(4 * c + r)];
    }
    t.matrix() = m;
    return t;
  }
  if (!node.matrix.empty()) Fail(path, "node '" + node.name + "': matrix must have 16 numbers");
  if (node.translation.size() == 3) {
    t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (node.rotation.size() == 4) {  // glTF: x, y, z, w
    const Eigen::Quaterniond q(
        node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    if (std::abs(q.norm() - 1) > 1e-3)
      Fail(path, "node '" + node.name + "': rotation is not a unit quaternion");
    t.rotate(q.normalized());
  }
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t;
}

struct Builder {
  const tinygltf::Model& model;
  const std::string& path;
  LoadedMesh out;
  std::map<std::array<float, 3>, int> vertex_of_position;  // joins bit-identical positions
  std::map<int, int> group_of_mesh;
  int depth = 0;

  void AddNode(int index, const Eigen::Affine3d& parent) {
    if (index < 0 || index >= static_cast<int>(model.nodes.size())) {
      Fail(path, "node " + std::to_string(index) + " does not exist");
    }
    if (++depth > 256) Fail(path, "the node hierarchy is deeper than 256 (a cycle?)");
    const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(index)];
    const Eigen::Affine3d transform = parent * NodeTransform(node, path);
    if (node.mesh >= 0) AddMesh(node.mesh, node.name, transform);
    for (int child : node.children) AddNode(child, transform);
    --depth;
  }

  int Group(int mesh_index, const std::string& node_name) {
    const auto found = group_of_mesh.find(mesh_index);
    if (found != group_of_mesh.end()) return found->second;
    const std::string& mesh_name = model.meshes[static_cast<std::size_t>(mesh_index)].name;
    out.mesh.group_names.push_back(!mesh_name.empty()   ? mesh_name
                                   : !node_name.empty() ? node_name
                                                        : "mesh " + std::to_string(mesh_index));
    const int group = static_cast<int>(out.mesh.group_names.size()) - 1;
    group_of_mesh[mesh_index] = group;
    return group;
  }

  void AddMesh(int mesh_index, const std::string& node_name, const Eigen::Affine3d& transform) {
    if (mesh_index >= static_cast<int>(model.meshes.size())) {
      Fail(path, "mesh " + std::to_string(mesh_index) + " does not exist");
    }
    const tinygltf::Mesh& mesh = model.meshes[static_cast<std::size_t>(mesh_index)];
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const std::string what =
          "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(p);
      AddPrimitive(mesh.primitives[p], what, Group(mesh_index, node_name), transform);
    }
  }

  void AddPrimitive(const tinygltf::Primitive& primitive,
                    const std::string& what,
                    int group,
                    const Eigen::Affine3d& transform) {
    const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      out.report.notes.push_back(path + ": " + what + " left out: points or lines (mode " +
                                 std::to_string(mode) + "), not a surface");
      return;
    }
    const auto position = primitive.attributes.find("POSITION");
    if (position == primitive.attributes.end()) Fail(path, what + ": no POSITION");
    const AccessorReader positions(model, position->second, path, what + " POSITION");
    if (positions.components() != 3 ||
        positions.component_type() != TINYGLTF_COMPONENT_TYPE_FLOAT) {
      Fail(path, what + ": POSITION must be float VEC3");
    }
    // Vertices of this primitive → mesh vertices (joined) and texture coordinates (kept).
    std::vector<int> vertex(positions.count()), texcoord(positions.count(), -1);
    for (std::size_t i = 0; i < positions.count(); ++i) {
      const Eigen::Vector3d p =
          transform *
          Eigen::Vector3d(positions.Get(i, 0), positions.Get(i, 1), positions.Get(i, 2));
      const std::array<float, 3> key = {
          static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
      const auto [it, inserted] =
          vertex_of_position.emplace(key, static_cast<int>(out.mesh.vertices_m.size()));
      if (inserted) out.mesh.vertices_m.emplace_back(key[0], key[1], key[2]);
      vertex[i] = it->second;
    }
    const auto uv = primitive.attributes.find("TEXCOORD_0");
    if (uv != primitive.attributes.end()) {
      const AccessorReader texcoords(model, uv->second, path, what + " TEXCOORD_0");
      if (texcoords.components() != 2 || texcoords.count() != positions.count()) {
        Fail(path, what + ": TEXCOORD_0 must be VEC2 with one element per vertex");
      }
      for (std::size_t i = 0; i < texcoords.count(); ++i) {
        texcoord[i] = static_cast<int>(out.mesh.texcoords.size());
        // glTF's v runs down the image; celestim's (OBJ's) up.
        out.mesh.texcoords.emplace_back(static_cast<float>(texcoords.Get(i, 0)),
                                        static_cast<float>(1.0 - texcoords.Get(i, 1)));
      }
    }
    std::vector<std::size_t> corners;
    if (primitive.indices >= 0) {
      const AccessorReader indices(model, primitive.indices, path, what + " indices");
      if (indices.components() != 1) Fail(path, what + ": indices must be SCALAR");
      for (std::size_t i = 0; i < indices.count(); ++i) {
        const double v = indices.Get(i, 0);
        if (v < 0 || v >= static_cast<double>(positions.count())) {
          Fail(path,
               what + ": index " + std::to_string(static_cast<long long>(v)) + " at " +
                   std::to_string(i) + " is outside its " + std::to_string(positions.count()) +
                   " vertices");
        }
        corners.push_back(static_cast<std::size_t>(v));
      }
    } else {
      for (std::size_t i = 0; i < positions.count(); ++i) corners.push_back(i);
    }
    const auto add = [&](std::size_t a, std::size_t b, std::size_t c) {
      out.mesh.faces.emplace_back(vertex[a], vertex[b], vertex[c]);
      out.mesh.face_texcoords.emplace_back(texcoord[a], texcoord[b], texcoord[c]);
      out.mesh.face_groups.push_back(group);
    };
    // A mirroring transform (negative determinant) turns the winding: glTF says to turn it back.
    const bool mirrored = transform.linear().determinant() < 0;
    const auto add_wound = [&](std::size_t a, std::size_t b, std::size_t c) {
      if (mirrored)
        add(a, c, b);
      else
        add(a, b, c);
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (corners.size() % 3 != 0)
        Fail(path,
             what + ": " + std::to_string(corners.size()) +
                 " corners is not a whole number of triangles");
      for (std::size_t i = 0; i + 2 < corners.size(); i += 3)
        add_wound(corners[i], corners[i + 1], corners[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < corners.size(); ++i) {
        if (i % 2 == 0)
          add_wound(corners[i], corners[i + 1], corners[i + 2]);
        else
          add_wound(corners[i + 1], corners[i], corners[i + 2]);
      }
    } else {
      for (std::size_t i = 1; i + 1 < corners.size(); ++i)
        add_wound(corners[0], corners[i], corners[i + 1]);
    }
  }
};

double SrgbToLinear(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

}  // namespace

LoadedMesh LoadGltf(const std::string& path) {
  const tinygltf::Model model = ReadModel(path);
  Builder builder{model, path, {}, {}, {}};
  std::vector<int> roots;
  if (model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())) {
    roots = model.scenes[static_cast<std::size_t>(model.defaultScene)].nodes;
  } else if (!model.scenes.empty()) {
    roots = model.scenes[0].nodes;
  } else {
    // No scene: every node that is no other node's child.
    std::vector<bool> child(model.nodes.size(), false);
    for (const tinygltf::Node& node : model.nodes) {
      for (int c : node.children) {
        if (c >= 0 && c < static_cast<int>(child.size())) child[static_cast<std::size_t>(c)] = true;
      }
    }
    for (std::size_t n = 0; n < model.nodes.size(); ++n) {
      if (!child[n]) roots.push_back(static_cast<int>(n));
    }
  }
  for (int root : roots) builder.AddNode(root, Eigen::Affine3d::Identity());
  LoadedMesh& out = builder.out;
  if (out.mesh.faces.empty()) Fail(path, "no triangles in the scene's nodes");
  const bool any_texcoord = std::any_of(out.mesh.face_texcoords.begin(),
                                        out.mesh.face_texcoords.end(),
                                        [](const Eigen::Vector3i& c) { return c.maxCoeff() >= 0; });
  if (!any_texcoord) {
    out.mesh.face_texcoords.clear();
    out.mesh.texcoords.clear();
  }
  if (out.mesh.group_names.size() <= 1) {
    out.mesh.face_groups.clear();
    out.mesh.group_names.clear();
  }
  std::vector<std::string> notes = std::move(out.report.notes);
  out.report = CheckAndCleanMesh(out.mesh, path);
  out.report.notes = std::move(notes);
  return out;
}

cv::Mat LoadGltfBaseColor(const std::string& path) {
  const tinygltf::Model model = ReadModel(path);
  for (std::size_t m = 0; m < model.materials.size(); ++m) {
    const tinygltf::PbrMetallicRoughness& pbr = model.materials[m].pbrMetallicRoughness;
    const int texture = pbr.baseColorTexture.index;
    if (texture < 0) continue;
    const std::string what = "material " + std::to_string(m) + " base colour texture";
    if (texture >= static_cast<int>(model.textures.size()))
      Fail(path, what + ": texture " + std::to_string(texture) + " does not exist");
    const int source = model.textures[static_cast<std::size_t>(texture)].source;
    if (source < 0 || source >= static_cast<int>(model.images.size()))
      Fail(path, what + ": no image");
    const tinygltf::Image& image = model.images[static_cast<std::size_t>(source)];
    const cv::Mat encoded(1,
                          static_cast<int>(image.image.size()),
                          CV_8UC1,
                          const_cast<unsigned char*>(image.image.data()));
    const cv::Mat decoded =
        image.image.empty() ? cv::Mat() : cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
    if (decoded.empty())
      Fail(path,
           what + ": image " + std::to_string(source) + " ('" + image.uri + "') cannot be decoded");
    if (decoded.depth() != CV_8U && decoded.depth() != CV_16U)
      Fail(path, what + ": image must be 8 or 16 bits per channel");
    cv::Mat unit;
    decoded.convertTo(unit, CV_32F, decoded.depth() == CV_8U ? 1.0 / 255 : 1.0 / 65535);
    // sRGB → linear per channel, then the luminance of the linear colour.
    cv::Mat linear = unit;
    for (int r = 0; r < linear.rows; ++r) {
      float* row = linear.ptr<float>(r);
      for (int i = 0; i < linear.cols * linear.channels(); ++i)
        row[i] = static_cast<float>(SrgbToLinear(row[i]));
    }
    const std::vector<double>& f = pbr.baseColorFactor;  // RGBA, linear
    const double factor = f.size() >= 3 ? 0.2126 * f[0] + 0.7152 * f[1] + 0.0722 * f[2] : 1.0;
    cv::Mat luminance;
    const int channels = linear.channels();
    if (channels == 1 || channels == 2) {
      std::vector<cv::Mat> planes;
      cv::split(linear, planes);
      luminance = planes[0];
    } else {
      // OpenCV decodes to BGR(A).
      std::vector<cv::Mat> planes;
      cv::split(linear, planes);
      luminance = 0.0722 * planes[0] + 0.7152 * planes[1] + 0.2126 * planes[2];
    }
    return luminance * factor;
  }
  return {};
}

void SaveGltf(const TriangleMesh& mesh,
              const std::string& path,
              const std::string& base_color_png) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "celestim";
  // One glTF vertex per (vertex, texture coordinate) pair.
  std::map<std::pair<int, int>, std::uint32_t> index_of;
  std::vector<float> positions, texcoords;
  const bool textured = mesh.HasTexcoords();
  const auto corner = [&](std::size_t f, int k) {
    const int v = mesh.faces[f][k];
    const int t = textured ? mesh.face_texcoords[f][k] : -1;
    const auto [it, inserted] =
        index_of.emplace(std::make_pair(v, t), static_cast<std::uint32_t>(index_of.size()));
    if (inserted) {
      for (int c = 0; c < 3; ++c)
        positions.push_back(mesh.vertices_m[static_cast<std::size_t>(v)][c]);
      if (textured) {
        const Eigen::Vector2f uv =
            t >= 0 ? mesh.texcoords[static_cast<std::size_t>(t)] : Eigen::Vector2f::Zero();
        texcoords.push_back(uv.x());
        texcoords.push_back(1.0f - uv.y());
      }
    }
    return it->second;
  };
  const std::size_t groups =
      mesh.HasGroups() ? std::max<std::size_t>(1, mesh.group_names.size()) : 1;
  std::vector<std::vector<std::uint32_t>> indices(groups);
  for (std::size_t f = 0; f < mesh.NumFaces(); ++f) {
    const std::size_t g = mesh.HasGroups() ? static_cast<std::size_t>(mesh.face_groups[f]) : 0;
    for (int k = 0; k < 3; ++k) indices[g].push_back(corner(f, k));
  }
  tinygltf::Buffer buffer;
  const auto append = [&](const void* data, std::size_t bytes, int target) {
    while (buffer.data.size() % 4) buffer.data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.data.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buffer.data.insert(buffer.data.end(), p, p + bytes);
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size()) - 1;
  };
  const auto accessor = [&](int view, int component, int type, std::size_t count) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component;
    a.type = type;
    a.count = count;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  };
  const std::size_t vertices = positions.size() / 3;
  const int position_accessor = accessor(
      append(positions.data(), positions.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_FLOAT,
      TINYGLTF_TYPE_VEC3,
      vertices);
  {
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
    for (std::size_t i = 0; i < vertices; ++i) {
      const Eigen::Vector3f p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    model.accessors[static_cast<std::size_t>(position_accessor)].minValues = {
        lo.x(), lo.y(), lo.z()};
    model.accessors[static_cast<std::size_t>(position_accessor)].maxValues = {
        hi.x(), hi.y(), hi.z()};
  }
  const int texcoord_accessor = textured ? accessor(append(texcoords.data(),
                                                           texcoords.size() * sizeof(float),
                                                           TINYGLTF_TARGET_ARRAY_BUFFER),
                                                    TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                    TINYGLTF_TYPE_VEC2,
                                                    vertices)
                                         : -1;
  int material = -1;
  if (!base_color_png.empty()) {
    std::ifstream in(base_color_png, std::ios::binary);
    if (!in) Fail(base_color_png, "cannot be read");
    const std::vector<unsigned char> png((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
    tinygltf::Image image;
    image.mimeType = "image/png";
    image.bufferView = append(png.data(), png.size(), 0);
    model.images.push_back(image);
    tinygltf::Texture texture;
    texture.source = 0;
    model.textures.push_back(texture);
    tinygltf::Material m;
    m.pbrMetallicRoughness.baseColorTexture.index = 0;
    model.materials.push_back(m);
    material = 0;
  }
  tinygltf::Scene scene;
  for (std::size_t g = 0; g < groups; ++g) {
    tinygltf::Mesh m;
    m.name = mesh.HasGroups() && g < mesh.group_names.size() ? mesh.group_names[g] : "body";
    tinygltf::Primitive primitive;
    primitive.attributes["POSITION"] = position_accessor;
    if (texcoord_accessor >= 0) primitive.attributes["TEXCOORD_0"] = texcoord_accessor;
    primitive.indices = accessor(append(indices[g].data(),
                                        indices[g].size() * sizeof(std::uint32_t),
                                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                 TINYGLTF_TYPE_SCALAR,
                                 indices[g].size());
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.material = material;
    m.primitives.push_back(primitive);
    model.meshes.push_back(m);
    tinygltf::Node node;
    node.mesh = static_cast<int>(g);
    node.name = m.name;
    model.nodes.push_back(node);
    scene.nodes.push_back(static_cast<int>(g));
  }
  model.buffers.push_back(buffer);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  const bool binary = Lowercase(fs::path(path).extension().string()) == ".glb";
  const std::string temporary =
      path + ".partial." + std::to_string(::getpid()) + fs::path(path).extension().string();
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, temporary, true, true, !binary, binary)) {
    fs::remove(temporary);
    Fail(path, "cannot be written");
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    fs::remove(temporary);
    Fail(path, "cannot be written: " + error.message());
  }
}

}  // namespace celestim
