// The program's own image at a frame's end (frame_image.h says what is read
// and what is put back). The layer's calls go through realProc, so the
// mirror never records them.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include "intercept/frame_image.h"

#include <cstring>
#include <vector>

#include "intercept/dispatch.h"
#include "intercept/inplace.h"

#ifndef GL_DRAW_BUFFER0
#define GL_DRAW_BUFFER0 0x8825
#endif

namespace restyle::intercept {

namespace {

using inplace::Caps;

// What the context has of the state a read depends on.
struct ReadFeatures {
  bool split_fbo = false;    // GL_READ_FRAMEBUFFER / GL_DRAW_FRAMEBUFFER (GL 3.0, ARB_fbo, ES 3)
  bool single_fbo = false;   // one framebuffer binding (ES 2, EXT_framebuffer_object)
  bool read_buffer = false;  // glReadBuffer (desktop GL, ES 3)
  bool pbo = false;          // GL_PIXEL_PACK_BUFFER
  bool transfer = false;     // pixel transfer scale, bias and map (compatibility contexts)
  std::vector<GLenum> pack;  // the pack pixel-store parameters it has
};

ReadFeatures readFeaturesOf(const Caps& caps) {
  ReadFeatures f;
  if (caps.es) {
    f.split_fbo = f.read_buffer = f.pbo = caps.major >= 3;
    f.single_fbo = !f.split_fbo;
    f.pack = {GL_PACK_ALIGNMENT};
    if (caps.major >= 3) f.pack.insert(f.pack.end(), {GL_PACK_ROW_LENGTH, GL_PACK_SKIP_ROWS, GL_PACK_SKIP_PIXELS});
    return f;
  }
  f.split_fbo = caps.at_least(3, 0) || inplace::hasExtension(caps, "GL_ARB_framebuffer_object");
  f.single_fbo = !f.split_fbo && inplace::hasExtension(caps, "GL_EXT_framebuffer_object");
  f.read_buffer = true;
  f.pbo = caps.at_least(2, 1) || inplace::hasExtension(caps, "GL_ARB_pixel_buffer_object");
  f.transfer = !caps.core;
  f.pack = {GL_PACK_SWAP_BYTES, GL_PACK_LSB_FIRST, GL_PACK_ROW_LENGTH, GL_PACK_SKIP_ROWS, GL_PACK_SKIP_PIXELS,
            GL_PACK_ALIGNMENT};
  if (caps.at_least(1, 2)) f.pack.insert(f.pack.end(), {GL_PACK_IMAGE_HEIGHT, GL_PACK_SKIP_IMAGES});
  return f;
}

constexpr GLenum kTransferFloats[] = {GL_RED_SCALE, GL_GREEN_SCALE, GL_BLUE_SCALE, GL_ALPHA_SCALE,
                                      GL_RED_BIAS,  GL_GREEN_BIAS,  GL_BLUE_BIAS,  GL_ALPHA_BIAS};

// The program's state that the read changes.
struct Saved {
  GLint draw_fbo = 0, read_fbo = 0, read_buffer = GL_NONE, pack_buffer = 0, map_color = 0;
  GLint pack[8] = {};
  GLfloat transfer[8] = {};
};

// Why the read could raise a GL error, or "" when it cannot: asked with
// queries that raise none, before anything is changed.
std::string whyNotReadable(const Caps& caps, const ReadFeatures& f, Saved& s) {
  auto getIntegerv = REAL(glGetIntegerv);
  if (f.transfer) {
    GLint list = 0;
    getIntegerv(GL_LIST_INDEX, &list);
    if (list != 0) return "a display list is being compiled";
  }
  if (f.split_fbo) {
    getIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &s.draw_fbo);
    getIntegerv(GL_READ_FRAMEBUFFER_BINDING, &s.read_fbo);
  } else if (f.single_fbo) {
    getIntegerv(GL_FRAMEBUFFER_BINDING, &s.draw_fbo);
    s.read_fbo = s.draw_fbo;
  }
  if (s.draw_fbo != 0) {
    auto check = f.split_fbo || caps.es ? REAL(glCheckFramebufferStatus) : REAL(glCheckFramebufferStatusEXT);
    if (!check || check(f.split_fbo ? GL_DRAW_FRAMEBUFFER : GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      return "the program's framebuffer object is incomplete";
    GLint samples = 0;
    getIntegerv(GL_SAMPLE_BUFFERS, &samples);
    if (samples > 0) return "the program draws into a multisampled framebuffer object";
  }
  return "";
}

// The buffer the program drew into, as a read buffer (GL_NONE: none).
GLenum drawnBuffer(const Caps& caps, const ReadFeatures& f) {
  if (!f.read_buffer) return GL_BACK;
  GLint drawn = GL_NONE;
  REAL(glGetIntegerv)(caps.es ? GL_DRAW_BUFFER0 : GL_DRAW_BUFFER, &drawn);
  if (drawn == GL_FRONT_AND_BACK) {
    GLboolean doublebuffer = GL_FALSE;
    REAL(glGetBooleanv)(GL_DOUBLEBUFFER, &doublebuffer);
    drawn = doublebuffer ? GL_BACK : GL_FRONT;
  }
  return GLenum(drawn);
}

void setForRead(const ReadFeatures& f, GLenum drawn, Saved& s) {
  auto getIntegerv = REAL(glGetIntegerv);
  auto pixelStorei = REAL(glPixelStorei);
  if (f.split_fbo && s.read_fbo != s.draw_fbo) CALL(glBindFramebuffer, (GL_READ_FRAMEBUFFER, GLuint(s.draw_fbo)));
  if (f.read_buffer) {
    getIntegerv(GL_READ_BUFFER, &s.read_buffer);  // the drawn framebuffer's own
    CALL(glReadBuffer, (drawn));
  }
  if (f.pbo) {
    getIntegerv(GL_PIXEL_PACK_BUFFER_BINDING, &s.pack_buffer);
    if (s.pack_buffer) CALL(glBindBuffer, (GL_PIXEL_PACK_BUFFER, 0));
  }
  for (size_t i = 0; i < f.pack.size(); ++i) {
    getIntegerv(f.pack[i], &s.pack[i]);
    pixelStorei(f.pack[i], f.pack[i] == GL_PACK_ALIGNMENT ? 4 : 0);
  }
  if (f.transfer) {
    for (size_t i = 0; i < 8; ++i) {
      CALL(glGetFloatv, (kTransferFloats[i], &s.transfer[i]));
      CALL(glPixelTransferf, (kTransferFloats[i], i < 4 ? 1.0f : 0.0f));
    }
    getIntegerv(GL_MAP_COLOR, &s.map_color);
    CALL(glPixelTransferi, (GL_MAP_COLOR, GL_FALSE));
  }
}

void restoreAfterRead(const ReadFeatures& f, const Saved& s) {
  if (f.transfer) {
    for (size_t i = 0; i < 8; ++i) CALL(glPixelTransferf, (kTransferFloats[i], s.transfer[i]));
    CALL(glPixelTransferi, (GL_MAP_COLOR, s.map_color));
  }
  for (size_t i = 0; i < f.pack.size(); ++i) REAL(glPixelStorei)(f.pack[i], s.pack[i]);
  if (f.pbo && s.pack_buffer) CALL(glBindBuffer, (GL_PIXEL_PACK_BUFFER, GLuint(s.pack_buffer)));
  if (f.read_buffer) CALL(glReadBuffer, (GLenum(s.read_buffer)));
  if (f.split_fbo && s.read_fbo != s.draw_fbo) CALL(glBindFramebuffer, (GL_READ_FRAMEBUFFER, GLuint(s.read_fbo)));
}

// The size to read: the drawable's, or for a framebuffer object the
// viewport's far corner.
bool readSize(const FrameTarget& target, const Saved& s, int& w, int& h) {
  if (s.draw_fbo == 0) return inplace::drawableSize(target, w, h);
  GLint vp[4] = {0, 0, 0, 0};
  REAL(glGetIntegerv)(GL_VIEWPORT, vp);
  w = vp[0] + vp[2];
  h = vp[1] + vp[3];
  return w > 0 && h > 0;
}

// glReadPixels rows run bottom to top; the image's top to bottom.
void flipRows(scene::FrameImage& image) {
  const size_t row = size_t(image.width) * 4;
  std::vector<uint8_t> tmp(row);
  for (uint32_t y = 0; y < image.height / 2; ++y) {
    uint8_t* a = image.rgba.data() + size_t(y) * row;
    uint8_t* b = image.rgba.data() + size_t(image.height - 1 - y) * row;
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
}

}  // namespace

bool readFrameImage(const FrameTarget& target, scene::FrameImage& image, std::string& why) {
  image = {};
  auto getString = REAL(glGetString);
  if (!getString || !REAL(glGetIntegerv) || !REAL(glGetBooleanv) || !REAL(glReadPixels) || !REAL(glPixelStorei)) {
    why = "the GL library lacks glReadPixels, glPixelStorei or glGetIntegerv";
    return false;
  }
  const auto* version = reinterpret_cast<const char*>(getString(GL_VERSION));
  if (!version) {
    why = "no GL context is current at the end of the frame";
    return false;
  }
  const Caps caps = inplace::capsOf(version);
  const ReadFeatures f = readFeaturesOf(caps);
  Saved s;
  why = whyNotReadable(caps, f, s);
  int w = 0, h = 0;
  if (why.empty() && !readSize(target, s, w, h)) why = "the size of the drawn buffer is not known";
  if (why.empty() && (uint32_t(w) > scene::kMaxFrameImageSide || uint32_t(h) > scene::kMaxFrameImageSide))
    why = "the drawn buffer is larger than " + std::to_string(scene::kMaxFrameImageSide) + " pixels a side";
  const GLenum drawn = why.empty() ? drawnBuffer(caps, f) : GLenum(GL_NONE);
  if (why.empty() && drawn == GL_NONE) why = "the program draws into no colour buffer";
  if (!why.empty()) return false;
  setForRead(f, drawn, s);
  image.width = uint32_t(w);
  image.height = uint32_t(h);
  image.rgba.resize(size_t(w) * size_t(h) * 4);
  REAL(glReadPixels)(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  restoreAfterRead(f, s);
  flipRows(image);
  return true;
}

}  // namespace restyle::intercept
