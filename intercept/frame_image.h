// The program's own image at the end of a captured frame, for `restyle
// capture --with-image` (RESTYLE_CAPTURE_IMAGE=1): the pixels of the buffer
// it drew into, read with the real glReadPixels on the frame's thread with
// its context current, before the swap, the program's read-back or glFinish
// that ends the frame (and before inplace draws over it).
//
// What is read: the current draw framebuffer's first draw buffer (the back
// buffer of a double-buffered window, the single or OSMesa buffer, or the
// program's own framebuffer object when one is bound), over the drawable
// (glXQueryDrawable, eglQuerySurface, OSMesa) or, for a framebuffer object,
// the viewport's far corner.
//
// GL state: the read framebuffer binding, the read buffer, the pack buffer
// binding, the pack pixel-store state and (compatibility contexts) the pixel
// transfer scale, bias and colour map are set for the read and put back.
// GL errors: the layer calls no glGetError, so the program's pending errors
// stay as they were; instead every condition under which the read could
// raise one is checked first with queries that cannot (an incomplete or
// multisampled framebuffer object, no colour buffer, a display list being
// compiled), and the image is then not read. A frame that ends at the
// program's exit (no swap or finish) has no image. OpenGL ES 2 has no read
// buffer to choose: its framebuffer's one colour buffer is read. Not put
// aside: the imaging subset's colour tables and colour matrix, which would
// apply to the read (Mesa has no ARB_imaging).
#pragma once

#include <string>

#include "intercept/present.h"
#include "scene/rsf_image.h"

namespace restyle::intercept {

// Reads the frame's image into image (top row first). False, with image
// empty and a one-line reason in why, when it cannot be read.
bool readFrameImage(const FrameTarget& target, scene::FrameImage& image, std::string& why);

}  // namespace restyle::intercept
