// Textures the program samples, mirrored for the styled frame (issue 14).
//
// restyle does not convert the program's uploads itself: GL already knows
// every way texels arrive (glTexImage*, sub-images, compressed images,
// copies from the framebuffer, pixel unpack buffers, the unpack state,
// generated mipmaps). The hooks of those calls only mark the texture bound
// there as changed; at the end of a frame, each texture the frame's states
// sample (scene::stateTextureUnit) that changed since it was last read is read back once,
// level 0 as RGBA8 (glGetTexImage, apitrace's way of dumping textures),
// with its base internal format and sampling parameters. So a texture costs
// one read per content, and only when a styled frame uses it; unchanged
// textures are handed on from what was read (shared, not copied).
//
// Limits: OpenGL ES has no glGetTexImage (its textures are not mirrored,
// one line says so); texels a texture gets without a texture call (drawn
// into through a framebuffer object) are read again only when a texture
// call marks it; a texture changed in the middle of a frame is read as it
// is at the frame's end. RESTYLE_MAX_TEXTURE_MB (default 512) caps the
// memory the read textures hold; over it a texture is drawn untextured.
#pragma once

#include <cstdint>

#include "scene/stream.h"

namespace restyle::intercept {
class Context;
}

namespace restyle::intercept::textures {

// A texture image call on `target` (GL_TEXTURE_2D, ...) changed the texture
// bound there on the active unit.
void changed(Context* c, uint32_t target);
// glTexParameter* on `target`: the bound texture's sampling parameters.
void paramsChanged(Context* c, uint32_t target);
// The program deleted textures.
void deleted(Context* c, int32_t n, const uint32_t* names);
// At the frame's end, with c current: the textures the frame's states
// sample, into s.textures.
void addFrameTextures(Context* c, scene::Stream& s);
// Bytes the read textures hold now, and the cap.
uint64_t heldBytes();
uint64_t capBytes();

}  // namespace restyle::intercept::textures
