#include "intercept/textures.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "intercept/hooks.h"
#include "intercept/layer.h"
#include "intercept/log.h"
#include "intercept/mirror.h"

#define REAL(name) RESTYLE_REAL(name)
#define CALL(name, args) RESTYLE_CALL_REAL(name, args)

namespace restyle::intercept::textures {

namespace {

// What the layer knows of one texture of a share group.
struct Entry {
  uint64_t version = 0;       // of its texels: a new one at every change (0: not seen changing yet)
  bool params_dirty = true;   // its sampling parameters changed since they were read
  scene::ProgramTexture read; // as last read (read.version: the texels' version then; 0: never read)
  bool refused = false;       // could not be read at this version (said once)
};

struct Global {
  std::mutex mutex;
  std::unordered_map<const ShareGroup*, std::unordered_map<uint32_t, Entry>> groups;
  std::unordered_map<const Context*, int> desktop;  // 0: OpenGL ES, 1: desktop GL, 2: and pixel buffer objects (2.1)
  std::set<std::string> said;
  uint64_t held = 0;
  uint64_t cap = 0;
};

Global& global() {
  static Global* g = [] {
    auto* p = new Global;  // never destroyed: hooks may run during exit
    const char* v = std::getenv("RESTYLE_MAX_TEXTURE_MB");
    const long mb = v && *v ? std::atol(v) : 512;
    p->cap = uint64_t(mb > 0 ? mb : 0) << 20;
    return p;
  }();
  return *g;
}

std::atomic<uint64_t> g_versions{0};

void sayOnce(Global& g, const std::string& line) {
  if (g.said.insert(line).second) log("%s", line.c_str());
}

int apiOf(Global& g, const Context* c) {
  auto [it, fresh] = g.desktop.try_emplace(c, 0);
  if (fresh) {
    auto get = REAL(glGetString);
    const char* v = get ? reinterpret_cast<const char*>(get(GL_VERSION)) : nullptr;
    const bool desktop = v && std::strncmp(v, "OpenGL ES", 9) != 0;
    const int major = desktop ? std::atoi(v) : 0;
    const char* dot = desktop ? std::strchr(v, '.') : nullptr;
    const int minor = dot ? std::atoi(dot + 1) : 0;
    it->second = !desktop ? 0 : (major > 2 || (major == 2 && minor >= 1)) ? 2 : 1;
  }
  return it->second;
}

GLenum bindingOf(uint32_t target) { return target == GL_TEXTURE_2D ? GL_TEXTURE_BINDING_2D : 0; }

// The base internal format (what texture environments see) of an internal
// format; unsized and sized forms, compressed S3TC/RGTC ones.
uint32_t baseFormat(GLint internal) {
  switch (internal) {
    case 1: case GL_LUMINANCE: case GL_LUMINANCE4: case GL_LUMINANCE8: case GL_LUMINANCE12: case GL_LUMINANCE16:
    case GL_COMPRESSED_LUMINANCE: case GL_SLUMINANCE: case GL_SLUMINANCE8:
      return GL_LUMINANCE;
    case 2: case GL_LUMINANCE_ALPHA: case GL_LUMINANCE4_ALPHA4: case GL_LUMINANCE6_ALPHA2: case GL_LUMINANCE8_ALPHA8:
    case GL_LUMINANCE12_ALPHA4: case GL_LUMINANCE12_ALPHA12: case GL_LUMINANCE16_ALPHA16:
    case GL_COMPRESSED_LUMINANCE_ALPHA: case GL_SLUMINANCE_ALPHA: case GL_SLUMINANCE8_ALPHA8:
      return GL_LUMINANCE_ALPHA;
    case GL_ALPHA: case GL_ALPHA4: case GL_ALPHA8: case GL_ALPHA12: case GL_ALPHA16: case GL_COMPRESSED_ALPHA:
      return GL_ALPHA;
    case GL_INTENSITY: case GL_INTENSITY4: case GL_INTENSITY8: case GL_INTENSITY12: case GL_INTENSITY16:
    case GL_COMPRESSED_INTENSITY:
      return GL_INTENSITY;
    case GL_RED: case GL_R8: case GL_R16: case GL_R16F: case GL_R32F: case GL_COMPRESSED_RED: case GL_COMPRESSED_RED_RGTC1:
      return GL_RED;
    case GL_RG: case GL_RG8: case GL_RG16: case GL_RG16F: case GL_RG32F: case GL_COMPRESSED_RG: case GL_COMPRESSED_RG_RGTC2:
      return GL_RG;
    case 3: case GL_RGB: case GL_R3_G3_B2: case GL_RGB4: case GL_RGB5: case GL_RGB8: case GL_RGB10: case GL_RGB12:
    case GL_RGB16: case GL_RGB565: case GL_SRGB: case GL_SRGB8: case GL_COMPRESSED_RGB: case GL_COMPRESSED_SRGB:
    case GL_COMPRESSED_RGB_S3TC_DXT1_EXT: case GL_RGB16F: case GL_RGB32F: case GL_R11F_G11F_B10F:
      return GL_RGB;
    default:
      return GL_RGBA;  // RGBA and its sized, sRGB and compressed (DXT1 with alpha, DXT3, DXT5) forms
  }
}

// Whether glGetTexImage may read an internal format as GL_RGBA /
// GL_UNSIGNED_BYTE: not depth or stencil, not integer.
bool colorReadable(GLint internal) {
  switch (internal) {
    case GL_DEPTH_COMPONENT: case GL_DEPTH_COMPONENT16: case GL_DEPTH_COMPONENT24: case GL_DEPTH_COMPONENT32:
    case GL_DEPTH_COMPONENT32F: case GL_DEPTH_STENCIL: case GL_DEPTH24_STENCIL8: case GL_DEPTH32F_STENCIL8:
    case GL_STENCIL_INDEX8: case GL_RGB10_A2UI:
      return false;
    default:
      // R8I .. RG32UI and RGBA32UI .. RGB8I.
      return !((internal >= GL_R8I && internal <= GL_RG32UI) || (internal >= GL_RGBA32UI && internal <= GL_RGB8I));
  }
}

// The pack state glGetTexImage reads through, saved and set to GL's defaults.
struct Pack {
  GLint alignment = 4, row_length = 0, skip_rows = 0, skip_pixels = 0, swap = 0, lsb = 0, buffer = 0, texture = 0;
};

Pack savePack(bool pbo) {
  Pack p;
  CALL(glGetIntegerv, (GL_PACK_ALIGNMENT, &p.alignment));
  CALL(glGetIntegerv, (GL_PACK_ROW_LENGTH, &p.row_length));
  CALL(glGetIntegerv, (GL_PACK_SKIP_ROWS, &p.skip_rows));
  CALL(glGetIntegerv, (GL_PACK_SKIP_PIXELS, &p.skip_pixels));
  CALL(glGetIntegerv, (GL_PACK_SWAP_BYTES, &p.swap));
  CALL(glGetIntegerv, (GL_PACK_LSB_FIRST, &p.lsb));
  if (pbo) CALL(glGetIntegerv, (GL_PIXEL_PACK_BUFFER_BINDING, &p.buffer));
  CALL(glGetIntegerv, (GL_TEXTURE_BINDING_2D, &p.texture));
  CALL(glPixelStorei, (GL_PACK_ALIGNMENT, 4));
  CALL(glPixelStorei, (GL_PACK_ROW_LENGTH, 0));
  CALL(glPixelStorei, (GL_PACK_SKIP_ROWS, 0));
  CALL(glPixelStorei, (GL_PACK_SKIP_PIXELS, 0));
  CALL(glPixelStorei, (GL_PACK_SWAP_BYTES, 0));
  CALL(glPixelStorei, (GL_PACK_LSB_FIRST, 0));
  if (p.buffer) CALL(glBindBuffer, (GL_PIXEL_PACK_BUFFER, 0));
  return p;
}

void restorePack(const Pack& p) {
  CALL(glPixelStorei, (GL_PACK_ALIGNMENT, p.alignment));
  CALL(glPixelStorei, (GL_PACK_ROW_LENGTH, p.row_length));
  CALL(glPixelStorei, (GL_PACK_SKIP_ROWS, p.skip_rows));
  CALL(glPixelStorei, (GL_PACK_SKIP_PIXELS, p.skip_pixels));
  CALL(glPixelStorei, (GL_PACK_SWAP_BYTES, p.swap));
  CALL(glPixelStorei, (GL_PACK_LSB_FIRST, p.lsb));
  if (p.buffer) CALL(glBindBuffer, (GL_PIXEL_PACK_BUFFER, GLuint(p.buffer)));
  CALL(glBindTexture, (GL_TEXTURE_2D, GLuint(p.texture)));
}

// Texture `name` bound (on the active unit): its sampling parameters.
void readParams(scene::ProgramTexture& t) {
  GLint v = 0;
  CALL(glGetTexParameteriv, (GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, &v));
  t.min_filter = uint32_t(v);
  CALL(glGetTexParameteriv, (GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, &v));
  t.mag_filter = uint32_t(v);
  CALL(glGetTexParameteriv, (GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, &v));
  t.wrap_s = uint32_t(v);
  CALL(glGetTexParameteriv, (GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, &v));
  t.wrap_t = uint32_t(v);
}

// glGetTexImage gives one- and two-component textures as (L, 0, 0, 1) and
// (L, 0, 0, A) (GL 4.6 compatibility, 8.11): spread as the texture
// environment sees them, (L, L, L, 1), (L, L, L, A) and (I, I, I, I).
void spreadComponents(uint32_t base, std::vector<uint8_t>& rgba) {
  if (base != GL_LUMINANCE && base != GL_LUMINANCE_ALPHA && base != GL_INTENSITY) return;
  for (size_t i = 0; i < rgba.size(); i += 4) {
    rgba[i + 1] = rgba[i + 2] = rgba[i];
    if (base == GL_INTENSITY) rgba[i + 3] = rgba[i];
  }
}

// Texture `name` bound: level 0's texels as RGBA8 into e.read, at e.version.
// False (with why) when it has no level 0 or would pass the cap.
bool readTexels(Global& g, uint32_t name, Entry& e, std::string& why) {
  GLint w = 0, h = 0, internal = 0;
  CALL(glGetTexLevelParameteriv, (GL_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, &w));
  CALL(glGetTexLevelParameteriv, (GL_TEXTURE_2D, 0, GL_TEXTURE_HEIGHT, &h));
  CALL(glGetTexLevelParameteriv, (GL_TEXTURE_2D, 0, GL_TEXTURE_INTERNAL_FORMAT, &internal));
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
    why = "texture " + std::to_string(name) + " has no level 0 image";
    return false;
  }
  if (!colorReadable(internal)) {
    // glGetTexImage as RGBA8 would be the program's GL_INVALID_OPERATION.
    why = "texture " + std::to_string(name) + " holds depth, stencil or integer texels: drawn untextured";
    return false;
  }
  const uint64_t bytes = uint64_t(w) * uint64_t(h) * 4;
  const uint64_t before = e.read.rgba ? e.read.rgba->size() : 0;
  if (g.held - before + bytes > g.cap) {
    why = "textures over RESTYLE_MAX_TEXTURE_MB (" + std::to_string(g.cap >> 20) + " MB): texture " +
          std::to_string(name) + " is drawn untextured";
    return false;
  }
  auto rgba = std::make_shared<std::vector<uint8_t>>(size_t(bytes));
  CALL(glGetTexImage, (GL_TEXTURE_2D, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba->data()));
  spreadComponents(baseFormat(internal), *rgba);
  g.held = g.held - before + bytes;
  e.read.name = name;
  e.read.version = e.version;
  e.read.width = uint32_t(w);
  e.read.height = uint32_t(h);
  e.read.base_format = baseFormat(internal);
  e.read.rgba = std::move(rgba);
  return true;
}

// The texture bound to target on the active unit (0: none, or a target not mirrored).
uint32_t boundTexture(uint32_t target) {
  const GLenum binding = bindingOf(target);
  GLint name = 0;
  if (binding) CALL(glGetIntegerv, (binding, &name));
  return name > 0 ? uint32_t(name) : 0;
}

}  // namespace

void changed(Context* c, uint32_t target) {
  const uint32_t name = boundTexture(target);
  if (!name) return;
  Global& g = global();
  std::lock_guard lock(g.mutex);
  Entry& e = g.groups[c->share().get()][name];
  e.version = ++g_versions;
  e.params_dirty = true;
  e.refused = false;
}

void paramsChanged(Context* c, uint32_t target) {
  const uint32_t name = boundTexture(target);
  if (!name) return;
  Global& g = global();
  std::lock_guard lock(g.mutex);
  g.groups[c->share().get()][name].params_dirty = true;
}

void deleted(Context* c, int32_t n, const uint32_t* names) {
  if (n <= 0 || !names) return;
  Global& g = global();
  std::lock_guard lock(g.mutex);
  auto& group = g.groups[c->share().get()];
  for (int32_t i = 0; i < n; ++i) {
    auto it = group.find(names[i]);
    if (it == group.end()) continue;
    if (it->second.read.rgba) g.held -= it->second.read.rgba->size();
    group.erase(it);
  }
}

void addFrameTextures(Context* c, scene::Stream& s) {
  std::vector<uint32_t> names;
  for (const scene::RenderState& st : s.states)
    if (const uint32_t t = scene::stateTexture(st)) names.push_back(t);
  if (names.empty() || recordingContext() != c) return;
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  Global& g = global();
  std::lock_guard lock(g.mutex);
  const int api = apiOf(g, c);
  if (api == 0) {
    sayOnce(g, "textures of OpenGL ES programs are not mirrored (no glGetTexImage): drawn untextured");
    return;
  }
  auto& group = g.groups[c->share().get()];
  bool bound = false;
  Pack saved;
  auto is_texture = REAL(glIsTexture);
  for (uint32_t name : names) {
    // A name the program deleted (or never made a texture): binding it
    // would make one.
    if (!is_texture || !is_texture(name)) continue;
    Entry& e = group[name];
    if (e.version == 0) e.version = ++g_versions;  // made before the layer saw it change
    const bool stale = e.read.version != e.version;
    if ((stale || e.params_dirty) && !e.refused) {
      if (!bound) saved = savePack(api == 2);
      bound = true;
      CALL(glBindTexture, (GL_TEXTURE_2D, name));
      std::string why;
      if (stale && !readTexels(g, name, e, why)) {
        e.refused = true;
        sayOnce(g, why);
      }
      readParams(e.read);
      e.params_dirty = false;
    }
    if (e.read.version == e.version && e.read.rgba) s.textures.push_back(e.read);
  }
  if (bound) restorePack(saved);
}

uint64_t heldBytes() {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  return g.held;
}

uint64_t capBytes() { return global().cap; }

}  // namespace restyle::intercept::textures
