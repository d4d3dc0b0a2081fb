// SPDX-License-Identifier: BSD-3-Clause
//
// Mesh files through assimp (glb2, obj, plyb exporters), the atlas through
// OpenCV's PNG encoder, point clouds through PCL's readers.
#include "somkb/mapping/mesh_export.h"

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace somkb::mapping {
namespace fs = std::filesystem;
namespace {

// Per-vertex normals, area-weighted from the faces (glTF viewers light with them).
std::vector<Eigen::Vector3f> VertexNormals(const TriangleMesh& m) {
  std::vector<Eigen::Vector3f> n(m.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : m.faces) {
    const Eigen::Vector3f c =
        (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
    for (std::uint32_t v : f) n[v] += c;
  }
  for (auto& x : n) {
    const float len = x.norm();
    x = len > 0 ? Eigen::Vector3f(x / len) : Eigen::Vector3f::UnitZ();
  }
  return n;
}

enum class Flavour { kGlb, kObj, kPly };

// The scene assimp exports. uv: texture coordinates (glb/obj); colours: vertex
// colours (ply, and glb when there is no atlas); texture: "*0" (embedded) or a file name.
std::unique_ptr<aiScene> MakeScene(const TexturedMesh& t,
                                   bool uv,
                                   bool colours,
                                   const std::string& texture,
                                   const std::vector<unsigned char>* embedded_png) {
  const TriangleMesh& m = t.mesh;
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("somkb_map");
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned int[1]{0};
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh*[1];
  aiMesh* mesh = new aiMesh;
  scene->mMeshes[0] = mesh;
  mesh->mName = aiString(std::string("map_surface"));
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mMaterialIndex = 0;
  const unsigned nv = static_cast<unsigned>(m.vertices.size());
  mesh->mNumVertices = nv;
  mesh->mVertices = new aiVector3D[nv];
  mesh->mNormals = new aiVector3D[nv];
  const std::vector<Eigen::Vector3f> normals = VertexNormals(m);
  for (unsigned v = 0; v < nv; ++v) {
    mesh->mVertices[v] = aiVector3D(m.vertices[v].x(), m.vertices[v].y(), m.vertices[v].z());
    mesh->mNormals[v] = aiVector3D(normals[v].x(), normals[v].y(), normals[v].z());
  }
  if (uv) {
    mesh->mTextureCoords[0] = new aiVector3D[nv];
    mesh->mNumUVComponents[0] = 2;
    // assimp's convention is OpenGL's (v up); ours is glTF's (v down).
    for (unsigned v = 0; v < nv; ++v)
      mesh->mTextureCoords[0][v] = aiVector3D(t.uvs[v].x(), 1.0f - t.uvs[v].y(), 0.0f);
  }
  if (colours && m.colors.size() == nv) {
    mesh->mColors[0] = new aiColor4D[nv];
    for (unsigned v = 0; v < nv; ++v)
      mesh->mColors[0][v] = aiColor4D(m.colors[v][0] / 255.0f, m.colors[v][1] / 255.0f,
                                      m.colors[v][2] / 255.0f, 1.0f);
  }
  const unsigned nf = static_cast<unsigned>(m.faces.size());
  mesh->mNumFaces = nf;
  mesh->mFaces = new aiFace[nf];
  for (unsigned f = 0; f < nf; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices = new unsigned int[3]{m.faces[f][0], m.faces[f][1], m.faces[f][2]};
  }
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial*[1];
  aiMaterial* mat = new aiMaterial;
  scene->mMaterials[0] = mat;
  aiString name(std::string("map_atlas"));
  mat->AddProperty(&name, AI_MATKEY_NAME);
  // Trimmed surfaces are open: their backs must not vanish.
  int two_sided = 1;
  mat->AddProperty(&two_sided, 1, AI_MATKEY_TWOSIDED);
  aiColor4D white(1, 1, 1, 1);
  mat->AddProperty(&white, 1, AI_MATKEY_COLOR_DIFFUSE);
  ai_real metallic = 0, roughness = 1;
  mat->AddProperty(&metallic, 1, AI_MATKEY_METALLIC_FACTOR);
  mat->AddProperty(&roughness, 1, AI_MATKEY_ROUGHNESS_FACTOR);
  if (!texture.empty()) {
    aiString path(texture);
    mat->AddProperty(&path, AI_MATKEY_TEXTURE(aiTextureType_DIFFUSE, 0));
    mat->AddProperty(&path, AI_MATKEY_TEXTURE(aiTextureType_BASE_COLOR, 0));
  }
  if (embedded_png != nullptr) {
    scene->mNumTextures = 1;
    scene->mTextures = new aiTexture*[1];
    aiTexture* tex = new aiTexture;
    scene->mTextures[0] = tex;
    tex->mWidth = static_cast<unsigned>(embedded_png->size());
    tex->mHeight = 0;  // compressed: mWidth is the byte count
    tex->pcData = new aiTexel[(embedded_png->size() + sizeof(aiTexel) - 1) / sizeof(aiTexel)];
    std::memcpy(tex->pcData, embedded_png->data(), embedded_png->size());
    std::strncpy(tex->achFormatHint, "png", HINTMAXTEXTURELEN - 1);
    tex->mFilename = aiString(std::string("atlas.png"));
  }
  return scene;
}

Status Export(const aiScene& scene, const char* format, const std::string& path) {
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, format, path) != aiReturn_SUCCESS)
    return IOError(path + ": assimp could not write it (" + exporter.GetErrorString() +
                   "); check the folder is writable");
  return Status::Ok();
}

}  // namespace

std::vector<std::string> MeshFiles::all() const {
  std::vector<std::string> v;
  for (const std::string* s : {&glb, &obj, &mtl, &png, &ply})
    if (!s->empty()) v.push_back(*s);
  return v;
}

Result<std::vector<unsigned char>> EncodePng(const std::vector<std::uint8_t>& rgb,
                                             int width,
                                             int height) {
  if (width <= 0 || height <= 0 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3)
    return InvalidArgumentError("png: the image is not width x height x 3 bytes");
  cv::Mat img(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> out;
  if (!cv::imencode(".png", bgr, out, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    return InternalError("png: OpenCV could not encode the atlas");
  return out;
}

Result<MeshFiles> WriteMeshFiles(const TexturedMesh& t,
                                 const std::string& dir,
                                 const std::string& stem) {
  const TriangleMesh& m = t.mesh;
  if (m.faces.empty()) return InvalidArgumentError("mesh export: the mesh has no faces");
  for (const auto& f : m.faces)
    if (f[0] >= m.vertices.size() || f[1] >= m.vertices.size() || f[2] >= m.vertices.size())
      return InvalidArgumentError("mesh export: a face refers to a vertex that does not exist");
  const bool textured =
      t.atlas_width > 0 && t.atlas_height > 0 && t.uvs.size() == m.vertices.size();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir))
    return IOError(dir + ": cannot create the output folder (" + ec.message() + ")");
  MeshFiles files;
  const fs::path base = fs::path(dir) / stem;
  files.glb = base.string() + ".glb";
  files.obj = base.string() + ".obj";
  files.mtl = base.string() + ".mtl";
  files.ply = base.string() + ".ply";
  std::vector<unsigned char> png;
  if (textured) {
    SOMKB_ASSIGN_OR_RETURN(png, EncodePng(t.atlas, t.atlas_width, t.atlas_height));
    files.png = base.string() + "_atlas.png";
    std::ofstream out(files.png, std::ios::binary);
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    out.close();
    if (!out) return IOError(files.png + ": write failed; check the folder is writable");
  }
  {
    auto scene =
        textured ? MakeScene(t, true, false, "*0", &png) : MakeScene(t, false, true, "", nullptr);
    SOMKB_RETURN_IF_ERROR(Export(*scene, "glb2", files.glb));
  }
  {
    auto scene = MakeScene(t, textured, false,
                           textured ? fs::path(files.png).filename().string() : "", nullptr);
    SOMKB_RETURN_IF_ERROR(Export(*scene, "obj", files.obj));
    if (!fs::exists(files.mtl)) files.mtl.clear();
  }
  {
    auto scene = MakeScene(t, false, true, "", nullptr);
    SOMKB_RETURN_IF_ERROR(Export(*scene, "plyb", files.ply));
  }
  return files;
}

Status WriteGlb(const TexturedMesh& t, const std::string& path) {
  if (t.mesh.faces.empty()) return InvalidArgumentError(path + ": the mesh has no faces");
  const bool textured =
      t.atlas_width > 0 && t.atlas_height > 0 && t.uvs.size() == t.mesh.vertices.size();
  std::vector<unsigned char> png;
  if (textured) {
    SOMKB_ASSIGN_OR_RETURN(png, EncodePng(t.atlas, t.atlas_width, t.atlas_height));
  }
  auto scene =
      textured ? MakeScene(t, true, false, "*0", &png) : MakeScene(t, false, true, "", nullptr);
  return Export(*scene, "glb2", path);
}

Result<PointSet> ReadPointCloud(const std::string& path) {
  if (!fs::is_regular_file(path)) return NotFoundError(path + ": no such file");
  const std::string ext = fs::path(path).extension().string();
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ext == ".ply" || ext == ".PLY")
    rc = pcl::io::loadPLYFile(path, blob);
  else if (ext == ".pcd" || ext == ".PCD")
    rc = pcl::io::loadPCDFile(path, blob);
  else
    return InvalidArgumentError(path + ": not a .ply or .pcd file");
  if (rc < 0)
    return CorruptionError(path + ": PCL could not read it (truncated or not a point cloud?)");
  bool normals = false, colours = false;
  for (const auto& f : blob.fields) {
    normals = normals || f.name == "normal_x";
    colours = colours || f.name == "rgb" || f.name == "rgba";
  }
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  PointSet out;
  out.points.reserve(cloud.size());
  for (const auto& p : cloud) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    out.points.push_back(p.getVector3fMap());
    if (normals) out.normals.push_back(p.getNormalVector3fMap());
    if (colours) out.colors.push_back({p.r, p.g, p.b});
  }
  if (out.points.empty()) return InvalidArgumentError(path + ": has no finite points");
  return out;
}

Result<TriangleMesh> ReadMeshFile(const std::string& path) {
  Assimp::Importer importer;
  // No post-processing: what was written is read as it is (assimp 5.2's
  // triangulation asserts on meshes that are triangles already).
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr || scene->mNumMeshes == 0)
    return CorruptionError(path + ": assimp could not read a mesh (" + importer.GetErrorString() +
                           ")");
  TriangleMesh out;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* m = scene->mMeshes[i];
    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v)
      out.vertices.emplace_back(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
    for (unsigned f = 0; f < m->mNumFaces; ++f)
      if (m->mFaces[f].mNumIndices == 3)
        out.faces.push_back({base + m->mFaces[f].mIndices[0], base + m->mFaces[f].mIndices[1],
                             base + m->mFaces[f].mIndices[2]});
  }
  return out;
}

}  // namespace somkb::mapping
