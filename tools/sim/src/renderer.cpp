#include "aeroact/sim/renderer.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <turbojpeg.h>

#include <cmath>
#include <cstring>

namespace aeroact::sim {
namespace {

const Vec3 kSun = Vec3(0.4, 0.3, 0.87).normalized();

double shade(const Vec3& normal) {
  return 0.6 + 0.4 * std::max(0.0, normal.dot(kSun));
}

void colour(const world::Colour& c, double light) {
  glColor3d(std::min(1.0, c.r * light), std::min(1.0, c.g * light), std::min(1.0, c.b * light));
}

// Procedural textures (grey levels; modulated by the object's colour).
std::vector<uint8_t> checker_texture(int n) {
  std::vector<uint8_t> t(n * n * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const bool dark = ((x * 2 / n) + (y * 2 / n)) % 2;
      const uint8_t g = static_cast<uint8_t>(dark ? 150 : 235) - static_cast<uint8_t>(((x * 7 + y * 13) % 11));
      std::memset(&t[(y * n + x) * 3], g, 3);
    }
  return t;
}

std::vector<uint8_t> brick_texture(int n) {
  std::vector<uint8_t> t(n * n * 3);
  const int rows = 4, cols = 2;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int row = y * rows / n;
      const int shifted = (x + (row % 2) * n / (2 * cols)) % n;
      const bool mortar = (y % (n / rows)) < 2 || (shifted % (n / cols)) < 2;
      const uint8_t g = mortar ? 120 : static_cast<uint8_t>(225 - (row * 17 + (shifted * cols / n) * 29) % 40);
      std::memset(&t[(y * n + x) * 3], g, 3);
    }
  return t;
}

GLuint upload(const std::vector<uint8_t>& pixels, int n) {
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glTexParameteri(GL_TEXTURE_2D, GL_GENERATE_MIPMAP, GL_TRUE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, n, n, 0, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  return id;
}

void draw_box(const world::SceneObject& o, GLuint texture) {
  const world::Shape& s = o.shape;
  const Mat3 R = Eigen::AngleAxisd(s.yaw, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 h = s.size / 2;
  // Faces as (normal axis, sign); corners in counter-clockwise order seen from outside.
  static const int faces[6][4][3] = {
      {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}}, {{-1, 1, -1}, {-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}},
      {{1, 1, -1}, {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}}, {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},
      {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}}, {{-1, 1, -1}, {1, 1, -1}, {1, -1, -1}, {-1, -1, -1}}};
  static const Vec3 normals[6] = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                                  -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
  if (o.textured) {
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, texture);
  }
  glBegin(GL_QUADS);
  for (int f = 0; f < 6; ++f) {
    colour(o.colour, shade(R * normals[f]));
    for (int c = 0; c < 4; ++c) {
      const Vec3 local(faces[f][c][0] * h.x(), faces[f][c][1] * h.y(), faces[f][c][2] * h.z());
      const Vec3 w = s.centre + R * local;
      if (o.textured) {
        // 1 texture repeat per metre along the face's horizontal extent and per 0.5 m up.
        const double along = std::abs(normals[f].x()) > 0.5 ? local.y() : local.x();
        glTexCoord2d(along, local.z() * 2);
      }
      glVertex3d(w.x(), w.y(), w.z());
    }
  }
  glEnd();
  if (o.textured) glDisable(GL_TEXTURE_2D);
}

void draw_cylinder(const world::SceneObject& o) {
  const world::Shape& s = o.shape;
  const int n = 32;
  const double r = s.size.x() / 2, z0 = s.centre.z() - s.size.z() / 2, z1 = s.centre.z() + s.size.z() / 2;
  glBegin(GL_QUADS);
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n, am = (a0 + a1) / 2;
    colour(o.colour, shade(Vec3(std::cos(am), std::sin(am), 0)));
    const double x0 = s.centre.x() + r * std::cos(a0), y0 = s.centre.y() + r * std::sin(a0);
    const double x1 = s.centre.x() + r * std::cos(a1), y1 = s.centre.y() + r * std::sin(a1);
    glVertex3d(x0, y0, z0);
    glVertex3d(x1, y1, z0);
    glVertex3d(x1, y1, z1);
    glVertex3d(x0, y0, z1);
  }
  glEnd();
  for (double z : {z1, z0}) {
    colour(o.colour, shade(Vec3(0, 0, z == z1 ? 1 : -1)));
    glBegin(GL_TRIANGLE_FAN);
    glVertex3d(s.centre.x(), s.centre.y(), z);
    for (int i = 0; i <= n; ++i) {
      const double a = 2 * M_PI * (z == z1 ? i : n - i) / n;
      glVertex3d(s.centre.x() + r * std::cos(a), s.centre.y() + r * std::sin(a), z);
    }
    glEnd();
  }
}

}  // namespace

struct Renderer::Context {
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> buffer;  // RGBA, bottom row first
  GLuint floor_texture = 0, wall_texture = 0;
};

Renderer::Renderer(const CameraModel& camera) : context_(std::make_unique<Context>()), camera_(camera) {
  context_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!context_->ctx) throw RenderError("OSMesa: cannot create an off-screen OpenGL context");
  context_->buffer.resize(static_cast<size_t>(camera.width) * camera.height * 4);
  if (!OSMesaMakeCurrent(context_->ctx, context_->buffer.data(), GL_UNSIGNED_BYTE, camera.width, camera.height))
    throw RenderError("OSMesa: cannot make the context current");
  context_->floor_texture = upload(checker_texture(64), 64);
  context_->wall_texture = upload(brick_texture(64), 64);
}

Renderer::~Renderer() {
  if (context_->ctx) OSMesaDestroyContext(context_->ctx);
}

RgbImage Renderer::render(const world::Scene& scene, const Vec3& body_p, const Quat& body_q) {
  const int W = camera_.width, H = camera_.height;
  // Contexts are per thread: make ours current in whichever thread renders.
  if (!OSMesaMakeCurrent(context_->ctx, context_->buffer.data(), GL_UNSIGNED_BYTE, W, H))
    throw RenderError("OSMesa: cannot make the context current");
  glViewport(0, 0, W, H);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glShadeModel(GL_FLAT);
  glClearColor(0.62f, 0.76f, 0.92f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  // Pinhole intrinsics as a frustum; pixel centres at integer coordinates (OpenCV convention),
  // so the image spans [-0.5, W - 0.5] x [-0.5, H - 0.5].
  const double n = camera_.near_m, f = camera_.far_m;
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-(camera_.cx + 0.5) * n / camera_.fx, (W - 0.5 - camera_.cx) * n / camera_.fx,
            -(H - 0.5 - camera_.cy) * n / camera_.fy, (camera_.cy + 0.5) * n / camera_.fy, n, f);

  // World -> GL eye: optical (x right, y down, z forward) -> GL (x right, y up, z backward).
  Vec3 c;
  Mat3 R_wo;
  camera_.pose(body_p, body_q, c, R_wo);
  Mat3 flip = Mat3::Identity();
  flip(1, 1) = -1;
  flip(2, 2) = -1;
  const Mat3 R = flip * R_wo.transpose();
  const Vec3 t = -R * c;
  double m[16] = {R(0, 0), R(1, 0), R(2, 0), 0, R(0, 1), R(1, 1), R(2, 1), 0,
                  R(0, 2), R(1, 2), R(2, 2), 0, t.x(),   t.y(),   t.z(),   1};
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(m);

  // Floor: a checkerboard of 1 m squares (two per texture repeat).
  const double half = scene.floor_size / 2;
  glEnable(GL_TEXTURE_2D);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glBindTexture(GL_TEXTURE_2D, context_->floor_texture);
  colour(scene.floor_colour, 1.0 / 0.9);
  glBegin(GL_QUADS);
  glTexCoord2d(-half / 2, -half / 2);
  glVertex3d(-half, -half, 0);
  glTexCoord2d(half / 2, -half / 2);
  glVertex3d(half, -half, 0);
  glTexCoord2d(half / 2, half / 2);
  glVertex3d(half, half, 0);
  glTexCoord2d(-half / 2, half / 2);
  glVertex3d(-half, half, 0);
  glEnd();
  glDisable(GL_TEXTURE_2D);

  for (const auto& o : scene.objects) {
    if (o.shape.kind == world::Shape::Kind::Box)
      draw_box(o, context_->wall_texture);
    else
      draw_cylinder(o);
  }
  glFinish();

  RgbImage image;
  image.width = W;
  image.height = H;
  image.rgb.resize(static_cast<size_t>(W) * H * 3);
  for (int v = 0; v < H; ++v) {
    const uint8_t* src = &context_->buffer[static_cast<size_t>(H - 1 - v) * W * 4];
    uint8_t* dst = &image.rgb[static_cast<size_t>(v) * W * 3];
    for (int u = 0; u < W; ++u) std::memcpy(dst + 3 * u, src + 4 * u, 3);
  }
  return image;
}

std::vector<uint8_t> encode_jpeg(const RgbImage& image, int quality) {
  tjhandle handle = tjInitCompress();
  if (!handle) throw RenderError("turbojpeg: cannot initialise the compressor");
  unsigned char* out = nullptr;
  unsigned long size = 0;
  const int rc = tjCompress2(handle, image.rgb.data(), image.width, 0, image.height, TJPF_RGB, &out, &size, TJSAMP_420,
                             quality, TJFLAG_FASTDCT);
  std::vector<uint8_t> jpeg;
  if (rc == 0) jpeg.assign(out, out + size);
  const std::string error = rc == 0 ? "" : tjGetErrorStr2(handle);
  tjFree(out);
  tjDestroy(handle);
  if (rc != 0) throw RenderError("turbojpeg: " + error);
  return jpeg;
}

RgbImage decode_jpeg(const std::vector<uint8_t>& jpeg) {
  tjhandle handle = tjInitDecompress();
  if (!handle) throw RenderError("turbojpeg: cannot initialise the decompressor");
  int w = 0, h = 0, sub = 0, space = 0;
  RgbImage image;
  if (tjDecompressHeader3(handle, jpeg.data(), jpeg.size(), &w, &h, &sub, &space) != 0) {
    tjDestroy(handle);
    throw RenderError("turbojpeg: not a JPEG");
  }
  image.width = w;
  image.height = h;
  image.rgb.resize(static_cast<size_t>(w) * h * 3);
  const int rc = tjDecompress2(handle, jpeg.data(), jpeg.size(), image.rgb.data(), w, 0, h, TJPF_RGB, 0);
  tjDestroy(handle);
  if (rc != 0) throw RenderError("turbojpeg: cannot decode");
  return image;
}

}  // namespace aeroact::sim
