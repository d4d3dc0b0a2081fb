// SPDX-License-Identifier: BSD-3-Clause
//
// The ray caster and the Kinect depth model on scenes whose answer is known.
#include "somkb/sim/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "somkb/sim/kitchen_model.h"
#include "somkb/sim/simulator.h"

namespace somkb::sim {
namespace {

using Eigen::Vector3d;

CameraIntrinsics Small(int width = 160, int height = 120) {
  CameraIntrinsics in;
  const double s = width / 640.0;
  in.width = width;
  in.height = height;
  in.fx = in.fy = 525.0 * s;
  in.cx = (width - 1) / 2.0;
  in.cy = (height - 1) / 2.0;
  return in;
}

Primitive BoxAt(const Eigen::Isometry3d& pose,
                const Vector3d& half,
                int object,
                bool specular = false) {
  Primitive p;
  p.shape = PrimitiveShape::kBox;
  p.pose = pose;
  p.half_extents = half;
  p.object = object;
  p.material.specular = specular;
  return p;
}

// Ray through pixel (u, v) in world coordinates, with camera z = 1.
Vector3d PixelRay(const Eigen::Isometry3d& cam, const CameraIntrinsics& in, int u, int v) {
  return cam.rotation() * Vector3d((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
}

TEST(SimRenderer, PlaneDepthComesBackWithinTheKinectNoiseModel) {
  // A wall 2 m away, turned 20 degrees so that disparity varies over it.
  Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
  wall.translate(Vector3d(2.0, 0.0, 1.0));
  wall.rotate(Eigen::AngleAxisd(20.0 * M_PI / 180.0, Vector3d::UnitZ()));
  const Vector3d half(0.01, 4.0, 4.0);
  auto renderer = SceneRenderer::Create({BoxAt(wall, half, 0)}, Vector3d(0, 0, 2.5));
  ASSERT_TRUE(renderer.ok()) << renderer.status();
  const Eigen::Isometry3d cam = LookAt(Vector3d(0, 0, 1), Vector3d(1, 0, 1));
  const CameraIntrinsics in = Small(320, 240);
  DepthNoiseModel noise;
  RenderedFrame f = (*renderer)->Render(cam, in, noise, 7, 2);

  const Vector3d n = wall.rotation() * Vector3d::UnitX();
  const Vector3d p0 = wall * Vector3d(-half.x(), 0, 0);  // the face towards the camera
  double sum = 0, sum2 = 0;
  int valid = 0, total = 0;
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const Vector3d d = PixelRay(cam, in, u, v);
      const double z = n.dot(p0 - cam.translation()) / n.dot(d);  // exact camera z of the plane
      ++total;
      const float measured = f.depth[v * in.width + u];
      ASSERT_NEAR(f.true_depth[v * in.width + u], z, 1e-4);
      if (measured == 0) continue;
      ++valid;
      const double r = (measured - z) / (z * z);
      sum += r;
      sum2 += r * r;
    }
  }
  ASSERT_GT(valid, 0.97 * total);  // a plane at 20 degrees has no dropouts
  const double mean = sum / valid, rms = std::sqrt(sum2 / valid);
  // The model: sigma_z = 1.4e-3 z^2 (noise + 1/8 px disparity quantisation).
  EXPECT_LT(std::fabs(mean), 2e-4);
  EXPECT_GT(rms, 0.7 * noise.sigma_z_coefficient);
  EXPECT_LT(rms, 1.3 * noise.sigma_z_coefficient);

  // Without noise the depth is exact.
  noise.enabled = false;
  RenderedFrame exact = (*renderer)->Render(cam, in, noise, 7, 1);
  for (size_t i = 0; i < exact.depth.size(); ++i)
    ASSERT_NEAR(exact.depth[i], exact.true_depth[i], 1e-6);
}

TEST(SimRenderer, NoDepthBeyondRangeAndAtGrazingAngles) {
  // A floor seen from 1 m height: far parts are beyond 4.5 m, near-horizon
  // parts are at grazing incidence; both give no reading but keep colour.
  auto renderer = SceneRenderer::Create(
      {BoxAt(Eigen::Isometry3d(Eigen::Translation3d(10, 0, -0.05)), Vector3d(20, 20, 0.05), 0)},
      Vector3d(0, 0, 3));
  ASSERT_TRUE(renderer.ok());
  const CameraIntrinsics in = Small();
  const Eigen::Isometry3d cam = LookAt(Vector3d(0, 0, 1.0), Vector3d(1, 0, 0.6));
  RenderedFrame f = (*renderer)->Render(cam, in, DepthNoiseModel(), 3, 2);
  int far_hits = 0, far_readings = 0, near_readings = 0, near_hits = 0;
  for (size_t i = 0; i < f.depth.size(); ++i) {
    if (f.true_depth[i] <= 0) continue;
    EXPECT_GT(f.rgb[3 * i] + f.rgb[3 * i + 1] + f.rgb[3 * i + 2], 0);
    if (f.true_depth[i] > 4.6) {
      ++far_hits;
      far_readings += f.depth[i] > 0;
    } else if (f.true_depth[i] < 3.0) {
      ++near_hits;
      near_readings += f.depth[i] > 0;
    }
  }
  ASSERT_GT(far_hits, 100);
  EXPECT_EQ(far_readings, 0);
  ASSERT_GT(near_hits, 100);
  EXPECT_GT(near_readings, 0.9 * near_hits);

  // A wall seen obliquely: pixels whose incidence exceeds 78 degrees return
  // nothing, those well below it return depth.
  Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
  wall.translate(Vector3d(2.0, 0.0, 1.0));
  wall.rotate(Eigen::AngleAxisd(80.0 * M_PI / 180.0, Vector3d::UnitZ()));
  auto grazing =
      SceneRenderer::Create({BoxAt(wall, Vector3d(0.01, 1.5, 1.0), 0)}, Vector3d(0, 0, 3));
  ASSERT_TRUE(grazing.ok());
  const Eigen::Isometry3d wall_cam = LookAt(Vector3d(0, 0, 1), Vector3d(1, 0, 1));
  RenderedFrame g = (*grazing)->Render(wall_cam, in, DepthNoiseModel(), 3, 1);
  const Vector3d normal = wall.rotation() * Vector3d::UnitX();
  int beyond = 0, within = 0, within_readings = 0;
  for (int v = 1; v + 1 < in.height; ++v) {
    for (int u = 1; u + 1 < in.width; ++u) {
      const size_t i = static_cast<size_t>(v) * in.width + u;
      if (g.true_depth[i] <= 0) continue;
      const Vector3d d = PixelRay(wall_cam, in, u, v).normalized();
      const Vector3d hit = wall_cam.translation() + g.true_depth[i] * PixelRay(wall_cam, in, u, v);
      if (std::fabs((wall.inverse() * hit).x()) < 0.0099) continue;  // a thin end face
      const double incidence = std::acos(std::fabs(d.dot(normal))) * 180.0 / M_PI;
      if (incidence > 78.5) {
        ++beyond;
        EXPECT_EQ(g.depth[i], 0.0f) << "incidence " << incidence;
      } else if (incidence < 75.0) {
        ++within;
        within_readings += g.depth[i] > 0;
      }
    }
  }
  EXPECT_GT(beyond, 50);
  ASSERT_GT(within, 50);
  EXPECT_GT(within_readings, 0.9 * within);
}

TEST(SimRenderer, BoxPixelsProjectBackToItsPose) {
  // A tilted box in front of a wall; every pixel labelled with the box must
  // back-project onto the box's surface.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Vector3d(1.6, 0.1, 0.9));
  pose.rotate(Eigen::AngleAxisd(0.5, Vector3d(0.3, 0.2, 1.0).normalized()));
  const Vector3d half(0.15, 0.1, 0.2);
  auto renderer = SceneRenderer::Create(
      {BoxAt(Eigen::Isometry3d(Eigen::Translation3d(3.0, 0, 1)), Vector3d(0.05, 3, 3), 0),
       BoxAt(pose, half, 1)},
      Vector3d(0, 0, 3));
  ASSERT_TRUE(renderer.ok());
  const CameraIntrinsics in = Small(320, 240);
  const Eigen::Isometry3d cam = LookAt(Vector3d(0, 0, 1.2), Vector3d(1.6, 0.1, 0.9));
  for (bool with_noise : {false, true}) {
    DepthNoiseModel noise;
    noise.enabled = with_noise;
    RenderedFrame f = (*renderer)->Render(cam, in, noise, 5, 2);
    int box_pixels = 0, readings = 0;
    for (int v = 0; v < in.height; ++v) {
      for (int u = 0; u < in.width; ++u) {
        const size_t i = static_cast<size_t>(v) * in.width + u;
        if (f.object[i] != 1) continue;
        ++box_pixels;
        if (f.depth[i] <= 0) continue;
        ++readings;
        const double z = f.depth[i];
        const Vector3d world = cam * Vector3d((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
        const Vector3d local = pose.inverse() * world;
        // Tolerance: 4 sigma of the depth model plus the quantisation step.
        const double tol = with_noise ? 4 * 1.4e-3 * z * z + z * z / (580.0 * 0.075 * 8) : 1e-4;
        const double excess = (local.cwiseAbs() - half).maxCoeff();
        ASSERT_LT(excess, tol) << "pixel " << u << "," << v;
        ASSERT_GT(excess, -tol) << "pixel " << u << "," << v << " lies inside the box";
      }
    }
    EXPECT_GT(box_pixels, 500);
    EXPECT_GT(readings, 0.8 * box_pixels);
  }
}

TEST(SimRenderer, SpecularSurfacesHaveColourButNoDepth) {
  auto renderer = SceneRenderer::Create(
      {BoxAt(Eigen::Isometry3d(Eigen::Translation3d(2.0, 0, 1)), Vector3d(0.02, 2, 2), 0),
       BoxAt(Eigen::Isometry3d(Eigen::Translation3d(1.9, 0, 1)), Vector3d(0.01, 0.15, 0.05), 1,
             true)},
      Vector3d(0, 0, 3));
  ASSERT_TRUE(renderer.ok());
  RenderedFrame f = (*renderer)->Render(LookAt(Vector3d(0, 0, 1), Vector3d(1, 0, 1)), Small(),
                                        DepthNoiseModel(), 9, 2);
  int specular = 0;
  for (size_t i = 0; i < f.depth.size(); ++i) {
    if (f.object[i] != 1) continue;
    ++specular;
    EXPECT_EQ(f.depth[i], 0.0f);
    EXPECT_GT(f.rgb[3 * i] + f.rgb[3 * i + 1] + f.rgb[3 * i + 2], 150);
  }
  EXPECT_GT(specular, 20);
}

TEST(SimRenderer, CylindersAndThreadsAgree) {
  Primitive cup;
  cup.shape = PrimitiveShape::kCylinder;
  cup.pose = Eigen::Isometry3d(Eigen::Translation3d(1.0, 0.0, 0.5));
  cup.half_extents = Vector3d(0.05, 0.05, 0.06);
  cup.object = 3;
  auto renderer = SceneRenderer::Create({cup}, Vector3d(0, 0, 3));
  ASSERT_TRUE(renderer.ok());
  // A ray straight at the cylinder's side hits it at x = 1 - r.
  RayHit hit = (*renderer)->Cast(Vector3d(0, 0, 0.5), Vector3d(1, 0, 0));
  ASSERT_EQ(hit.primitive, 0);
  EXPECT_NEAR(hit.t, 0.95, 1e-5);
  EXPECT_NEAR(hit.normal.x(), -1.0, 1e-5);
  // From above it meets the top cap.
  hit = (*renderer)->Cast(Vector3d(1.0, 0.01, 2.0), Vector3d(0, 0, -1));
  ASSERT_EQ(hit.primitive, 0);
  EXPECT_NEAR(hit.t, 2.0 - 0.56, 1e-5);
  EXPECT_EQ((*renderer)->Cast(Vector3d(0, 0, 0.7), Vector3d(1, 0, 0)).primitive, -1);

  const Eigen::Isometry3d cam = LookAt(Vector3d(0, 0, 0.6), Vector3d(1, 0, 0.5));
  RenderedFrame one = (*renderer)->Render(cam, Small(), DepthNoiseModel(), 4, 1);
  RenderedFrame three = (*renderer)->Render(cam, Small(), DepthNoiseModel(), 4, 3);
  EXPECT_EQ(one.rgb, three.rgb);
  EXPECT_EQ(one.depth, three.depth);
  EXPECT_EQ(one.object, three.object);
}

TEST(SimRenderer, RejectsDegeneratePrimitivesAndBadIntrinsics) {
  auto bad = SceneRenderer::Create(
      {BoxAt(Eigen::Isometry3d::Identity(), Vector3d(0.1, -0.1, 0.1), 4)}, Vector3d::Zero());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("object 4"), std::string::npos);
  CameraIntrinsics in;
  in.fx = 0;
  EXPECT_FALSE(in.Validate().ok());
  DepthNoiseModel noise;
  noise.max_range = 0.1;
  EXPECT_FALSE(noise.Validate().ok());
}

}  // namespace
}  // namespace somkb::sim
