#include "intentsim/render/renderer.h"

#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "angles.h"
#include "cairo_util.h"
#include "osmesa_memory.h"
#include "overlay.h"

namespace intentsim::render {
namespace {

using sim::kPi;
constexpr int kCylinderSegments = 32;
constexpr int kSphereStacks = 12;
constexpr int kSphereSlices = 20;
constexpr double kFloorTile = 0.5;         // metres
constexpr double kFloorMargin = 1.5;       // metres around the scene
constexpr double kHitSphereRadius = 0.02;  // metres

const Eigen::Vector3d kBackground(0.84, 0.87, 0.91);
const Eigen::Vector3d kFloorLight(0.78, 0.78, 0.76);
const Eigen::Vector3d kFloorDark(0.68, 0.68, 0.66);
const Eigen::Vector3d kSkin(0.88, 0.72, 0.60);
const Eigen::Vector3d kShirt(0.32, 0.42, 0.62);
const Eigen::Vector3d kTrousers(0.25, 0.26, 0.32);

// What shows where the human faces; drawn only, never part of the model's collision shapes.
// The visor, in the goggles frame (forward -Y, up +Z): 15 cm wide, 4.5 cm high, from 1.5 cm
// behind the goggles point to 5.5 cm ahead of it, so that it stands out of the head sphere both
// at the model's goggles point (9.6 cm ahead of the sphere's centre) and at a recorded goggles
// pose that sits a little deeper in the head.
const Eigen::Vector3d kVisorSize(0.15, 0.07, 0.045);
const Eigen::Vector3d p_GVisor(0.0, -0.02, 0.0);
// The thumb, a 5.5 x 2.2 x 2 cm stub in the wrist frame: from the forward (-Y) edge of the hand
// plate near the wrist, pointing forward and along the hand at 45 degrees. In MoGaze's rest pose
// (palms down, arms out) it points forward, so a turn of the hand about the forearm moves it.
const Eigen::Vector3d kThumbSize(0.055, 0.022, 0.02);
constexpr double kThumbBack = 0.025;  // metres from the hand centre towards the wrist
constexpr double kThumbEdge = -0.03;  // y of its base in the wrist frame, metres

void UnitCube() {
  // Faces of [-0.5, 0.5]^3: normal axis, sign.
  glBegin(GL_QUADS);
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const Eigen::Vector3d u = Eigen::Vector3d::Unit((axis + 1) % 3);
      const Eigen::Vector3d v = Eigen::Vector3d::Unit((axis + 2) % 3);
      // Counter-clockwise seen from outside.
      const Eigen::Vector3d c = 0.5 * n;
      const std::array<Eigen::Vector3d, 4> q =
          sign > 0 ? std::array<Eigen::Vector3d, 4>{c - 0.5 * u - 0.5 * v, c + 0.5 * u - 0.5 * v,
                                                    c + 0.5 * u + 0.5 * v, c - 0.5 * u + 0.5 * v}
                   : std::array<Eigen::Vector3d, 4>{c - 0.5 * u - 0.5 * v, c - 0.5 * u + 0.5 * v,
                                                    c + 0.5 * u + 0.5 * v, c + 0.5 * u - 0.5 * v};
      glNormal3d(n.x(), n.y(), n.z());
      for (const auto& p : q) glVertex3d(p.x(), p.y(), p.z());
    }
  }
  glEnd();
}

void UnitCylinder() {
  // Radius 1, z in [-0.5, 0.5].
  glBegin(GL_QUAD_STRIP);
  for (int i = 0; i <= kCylinderSegments; ++i) {
    const double a = 2.0 * kPi * i / kCylinderSegments;
    const double c = std::cos(a), s = std::sin(a);
    glNormal3d(c, s, 0.0);
    glVertex3d(c, s, 0.5);
    glVertex3d(c, s, -0.5);
  }
  glEnd();
  for (int sign = -1; sign <= 1; sign += 2) {
    glBegin(GL_TRIANGLE_FAN);
    glNormal3d(0.0, 0.0, sign);
    glVertex3d(0.0, 0.0, 0.5 * sign);
    for (int i = 0; i <= kCylinderSegments; ++i) {
      const double a = 2.0 * kPi * (sign > 0 ? i : kCylinderSegments - i) / kCylinderSegments;
      glVertex3d(std::cos(a), std::sin(a), 0.5 * sign);
    }
    glEnd();
  }
}

void UnitSphere() {
  for (int i = 0; i < kSphereStacks; ++i) {
    const double t0 = kPi * i / kSphereStacks - 0.5 * kPi;
    const double t1 = kPi * (i + 1) / kSphereStacks - 0.5 * kPi;
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= kSphereSlices; ++j) {
      const double a = 2.0 * kPi * j / kSphereSlices;
      for (double t : {t1, t0}) {
        const double x = std::cos(t) * std::cos(a), y = std::cos(t) * std::sin(a), z = std::sin(t);
        glNormal3d(x, y, z);
        glVertex3d(x, y, z);
      }
    }
    glEnd();
  }
}

void Colour(const Eigen::Vector3d& c) { glColor3d(c.x(), c.y(), c.z()); }

// Multiplies the modelview by X (column-major 4x4, as OpenGL wants it).
void MultPose(const Eigen::Isometry3d& X) {
  const Eigen::Matrix4d m = X.matrix();
  glMultMatrixd(m.data());
}

}  // namespace

struct Renderer::Impl {
  RenderOptions options;
  OSMesaContext context = nullptr;
  internal::OsMesaThreading threading;  // llvmpipe's threads (address_space.h)
  std::vector<std::uint8_t> buffer;     // RGBA, rows bottom-up
  int buffer_w = 0, buffer_h = 0;
  std::string gl_renderer, gl_version;
  GLuint cube = 0, cylinder = 0, sphere = 0, floor = 0;
  std::array<int, 4> floor_key = {0, 0, 0, 0};  // first tile x, y and tile counts
  internal::SurfacePtr surface;

  void MakeCurrent(int w, int h) {
    if (w != buffer_w || h != buffer_h) {
      internal::CheckRenderHeadroom(w, h, threading);
      buffer.assign(static_cast<size_t>(w) * h * 4, 0);
      buffer_w = w;
      buffer_h = h;
      surface = internal::MakeSurface(w, h);
    }
    if (!OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, w, h)) {
      throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed for a " + std::to_string(w) + "x" +
                               std::to_string(h) + " buffer");
    }
  }

  void BuildLists() {
    cube = glGenLists(3);
    cylinder = cube + 1;
    sphere = cube + 2;
    glNewList(cube, GL_COMPILE);
    UnitCube();
    glEndList();
    glNewList(cylinder, GL_COMPILE);
    UnitCylinder();
    glEndList();
    glNewList(sphere, GL_COMPILE);
    UnitSphere();
    glEndList();
  }

  // The checkerboard floor under the scene; rebuilt only when the scene's extent changes.
  void DrawFloor(const sim::SceneModel& scene) {
    const Eigen::AlignedBox3d box = SceneBounds(scene);
    const int x0 = static_cast<int>(std::floor((box.min().x() - kFloorMargin) / kFloorTile));
    const int y0 = static_cast<int>(std::floor((box.min().y() - kFloorMargin) / kFloorTile));
    const int nx = static_cast<int>(std::ceil((box.max().x() + kFloorMargin) / kFloorTile)) - x0;
    const int ny = static_cast<int>(std::ceil((box.max().y() + kFloorMargin) / kFloorTile)) - y0;
    const std::array<int, 4> key = {x0, y0, nx, ny};
    if (floor == 0 || key != floor_key) {
      if (floor == 0) floor = glGenLists(1);
      floor_key = key;
      glNewList(floor, GL_COMPILE);
      glBegin(GL_QUADS);
      glNormal3d(0.0, 0.0, 1.0);
      for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
          Colour(((x0 + i + y0 + j) & 1) ? kFloorDark : kFloorLight);
          const double ax = (x0 + i) * kFloorTile, ay = (y0 + j) * kFloorTile;
          glVertex3d(ax, ay, 0.0);
          glVertex3d(ax + kFloorTile, ay, 0.0);
          glVertex3d(ax + kFloorTile, ay + kFloorTile, 0.0);
          glVertex3d(ax, ay + kFloorTile, 0.0);
        }
      }
      glEnd();
      glEndList();
    }
    // Slightly below z = 0 so objects standing on the floor do not flicker against it.
    glPushMatrix();
    glTranslated(0.0, 0.0, -0.001);
    glCallList(floor);
    glPopMatrix();
  }

  void DrawShape(const Eigen::Isometry3d& X_WS, int kind, const Eigen::Vector3d& size) {
    glPushMatrix();
    MultPose(X_WS);
    if (kind == 0) {  // box, full extents
      glScaled(size.x(), size.y(), size.z());
      glCallList(cube);
    } else if (kind == 1) {  // cylinder (radius, length)
      glScaled(size.x(), size.x(), size.y());
      glCallList(cylinder);
    } else {  // sphere (radius)
      glScaled(size.x(), size.x(), size.x());
      glCallList(sphere);
    }
    glPopMatrix();
  }

  void DrawScene(const Snapshot& s) {
    const sim::SceneModel& scene = *s.scene;
    for (int b = 0; b < scene.num_bodies(); ++b) {
      const sim::SceneBody& body = scene.body(b);
      const Eigen::Isometry3d& X_WB = internal::BodyPose(s, b);
      for (const sim::SceneShape& shape : body.shapes) {
        glColor4d(shape.rgba[0], shape.rgba[1], shape.rgba[2], 1.0);
        DrawShape(X_WB * shape.X_BS, shape.type == sim::SceneShape::Type::kBox ? 0 : 1, shape.size);
      }
    }
  }

  // The visor at X_WG and a thumb on each hand (see kVisorSize, kThumbSize).
  void DrawFacing(const sim::HumanModel& model, const sim::HumanPose& pose,
                  const Eigen::Isometry3d& X_WG) {
    Colour(kVisorColour);
    Eigen::Isometry3d X_GV = Eigen::Isometry3d::Identity();
    X_GV.translation() = p_GVisor;
    DrawShape(X_WG * X_GV, 0, kVisorSize);
    Colour(kSkin);
    for (const sim::HumanPoint* hand : {&model.left_hand(), &model.right_hand()}) {
      // Distal is +X for the left hand and -X for the right (the side of the hand centre).
      const double side = hand->p_JP.x() >= 0.0 ? 1.0 : -1.0;
      const Eigen::Vector3d d_J = Eigen::Vector3d(side, -1.0, 0.0).normalized();
      Eigen::Isometry3d X_JT = Eigen::Isometry3d::Identity();
      X_JT.linear() = Eigen::AngleAxisd(std::atan2(-1.0, side), Eigen::Vector3d::UnitZ()).matrix();
      X_JT.translation() =
          Eigen::Vector3d(hand->p_JP.x() - side * kThumbBack, kThumbEdge, hand->p_JP.z()) +
          0.5 * kThumbSize.x() * d_J;
      DrawShape(pose.X_WJ[hand->joint] * X_JT, 0, kThumbSize);
    }
  }

  void DrawHuman(const sim::HumanModel& model, const sim::HumanPose& pose) {
    using J = sim::HumanJoint;
    for (int j = 0; j < model.num_joints() && j < sim::kNumHumanJoints; ++j) {
      const J joint = static_cast<J>(j);
      const bool head = joint == J::kHead || joint == J::kNeck;
      const bool legs = j >= static_cast<int>(J::kLHip) || joint == J::kBase;
      const bool hands = joint == J::kLWrist || joint == J::kRWrist;
      Colour(head || hands ? kSkin : (legs ? kTrousers : kShirt));
      for (const sim::LinkShape& shape : model.joint(j).shapes) {
        const int kind = shape.type == sim::LinkShape::Type::kBox        ? 0
                         : shape.type == sim::LinkShape::Type::kCylinder ? 1
                                                                         : 2;
        DrawShape(pose.X_WJ[j] * shape.X_JS, kind, shape.size);
      }
    }
  }

  void DrawGaze(const GazeOverlay& gaze) {
    const Eigen::Vector3d end =
        gaze.hit_W
            ? *gaze.hit_W
            : Eigen::Vector3d(gaze.origin_W + gaze.miss_length * gaze.direction_W.normalized());
    glDisable(GL_LIGHTING);
    Colour(kGazeColour);
    glLineWidth(static_cast<float>(options.gaze_line_width_px));
    glBegin(GL_LINES);
    glVertex3d(gaze.origin_W.x(), gaze.origin_W.y(), gaze.origin_W.z());
    glVertex3d(end.x(), end.y(), end.z());
    glEnd();
    if (gaze.hit_W) {
      Eigen::Isometry3d X_WH = Eigen::Isometry3d::Identity();
      X_WH.translation() = *gaze.hit_W;
      DrawShape(X_WH, 2, Eigen::Vector3d::Constant(kHitSphereRadius));
    }
  }

  void SetUpView(const Snapshot& s) {
    glViewport(0, 0, s.width_px, s.height_px);
    glClearColor(kBackground.x(), kBackground.y(), kBackground.z(), 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glEnable(GL_CULL_FACE);
    glShadeModel(GL_SMOOTH);
    glMatrixMode(GL_PROJECTION);
    const Eigen::Matrix4d P = s.camera.Projection(static_cast<double>(s.width_px) / s.height_px);
    glLoadMatrixd(P.data());
    glMatrixMode(GL_MODELVIEW);
    const Eigen::Matrix4d V = s.camera.X_CW().matrix();
    glLoadMatrixd(V.data());
    if (options.lighting) {
      // A key light from above and in front of the shelves plus a weaker fill, fixed in world.
      glEnable(GL_LIGHTING);
      glEnable(GL_NORMALIZE);
      glEnable(GL_COLOR_MATERIAL);
      glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
      const GLfloat ambient[] = {0.32f, 0.32f, 0.34f, 1.0f};
      glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
      const GLfloat key_dir[] = {0.45f, -0.55f, 1.0f, 0.0f};
      const GLfloat key_diffuse[] = {0.62f, 0.62f, 0.6f, 1.0f};
      const GLfloat fill_dir[] = {-0.6f, 0.5f, 0.4f, 0.0f};
      const GLfloat fill_diffuse[] = {0.22f, 0.22f, 0.25f, 1.0f};
      const GLfloat none[] = {0.0f, 0.0f, 0.0f, 1.0f};
      glEnable(GL_LIGHT0);
      glLightfv(GL_LIGHT0, GL_POSITION, key_dir);
      glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
      glLightfv(GL_LIGHT0, GL_AMBIENT, none);
      glLightfv(GL_LIGHT0, GL_SPECULAR, none);
      glEnable(GL_LIGHT1);
      glLightfv(GL_LIGHT1, GL_POSITION, fill_dir);
      glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
      glLightfv(GL_LIGHT1, GL_AMBIENT, none);
      glLightfv(GL_LIGHT1, GL_SPECULAR, none);
    } else {
      glDisable(GL_LIGHTING);
    }
  }

  // The GL buffer (RGBA, bottom-up) into the cairo surface (xRGB, top-down).
  void CopyToSurface(int w, int h) {
    cairo_surface_flush(surface.get());
    const int stride = cairo_image_surface_get_stride(surface.get());
    unsigned char* data = cairo_image_surface_get_data(surface.get());
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* in = buffer.data() + static_cast<size_t>(h - 1 - y) * w * 4;
      auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < w; ++x) {
        row[x] = 0xff000000u | (std::uint32_t{in[4 * x]} << 16) |
                 (std::uint32_t{in[4 * x + 1]} << 8) | std::uint32_t{in[4 * x + 2]};
      }
    }
    cairo_surface_mark_dirty(surface.get());
  }
};

Renderer::Renderer(const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Validate();
  impl_->options = options;
  const internal::OsMesaThreading threading = internal::PrepareForOsMesa();
  impl_->threading = threading;
  internal::CheckRenderHeadroom(0, 0, threading);
  impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (impl_->context == nullptr) {
    // Under an address-space limit a NULL context is llvmpipe out of memory.
    const sim::AddressSpace space = sim::ReadAddressSpace();
    if (space.limit_bytes) throw internal::OsMesaOutOfMemory(space, threading, 0, 0, 0);
    throw std::runtime_error(
        "OSMesa: OSMesaCreateContextExt(OSMESA_RGBA, 24 depth bits) failed; is libosmesa6 "
        "installed and working (try LIBGL_ALWAYS_SOFTWARE=1)?");
  }
  impl_->MakeCurrent(16, 16);
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  impl_->gl_renderer = renderer ? renderer : "unknown";
  impl_->gl_version = version ? version : "unknown";
  impl_->BuildLists();
}

Renderer::~Renderer() {
  if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&& other) noexcept {
  if (this != &other) {
    if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
    impl_ = std::move(other.impl_);
  }
  return *this;
}

const RenderOptions& Renderer::options() const { return impl_->options; }
const std::string& Renderer::gl_renderer() const { return impl_->gl_renderer; }
const std::string& Renderer::gl_version() const { return impl_->gl_version; }

void Renderer::Render(const Snapshot& snapshot, Image* image) {
  ValidateSnapshot(snapshot, impl_->options);
  Impl& m = *impl_;
  const int w = snapshot.width_px, h = snapshot.height_px;
  m.MakeCurrent(w, h);
  m.SetUpView(snapshot);
  if (m.options.draw_floor) m.DrawFloor(*snapshot.scene);
  m.DrawScene(snapshot);
  if (snapshot.human_pose) {
    m.DrawHuman(*snapshot.human_model, *snapshot.human_pose);
    m.DrawFacing(*snapshot.human_model, *snapshot.human_pose,
                 snapshot.X_WGoggles.value_or(snapshot.human_pose->X_WGoggles));
  }
  if (snapshot.gaze) m.DrawGaze(*snapshot.gaze);
  glFinish();
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) {
    throw std::runtime_error("OpenGL error " + std::to_string(error) + " while drawing a " +
                             std::to_string(w) + "x" + std::to_string(h) + " snapshot");
  }
  m.CopyToSurface(w, h);
  internal::ContextPtr cr = internal::MakeContext(m.surface.get());
  internal::DrawOverlays(cr.get(), snapshot, m.options);
  cr.reset();
  internal::SurfaceToImage(m.surface.get(), image);
}

Image Renderer::Render(const Snapshot& snapshot) {
  Image image;
  Render(snapshot, &image);
  return image;
}

}  // namespace intentsim::render
