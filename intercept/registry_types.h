// ABI-level spellings of the types the Khronos registry uses in GL and GLX
// prototypes, for the generated forwarders only (entrypoints.cpp). That file
// includes no GL, GLX or X11 header, so its definitions never clash with a
// header's prototype; only the calling convention has to match, and these
// types have the sizes the system headers give them on Linux x86_64/aarch64.
#pragma once

#include <cstddef>
#include <cstdint>

typedef unsigned int GLenum;
typedef unsigned char GLboolean;
typedef unsigned int GLbitfield;
typedef void GLvoid;
typedef signed char GLbyte;
typedef unsigned char GLubyte;
typedef short GLshort;
typedef unsigned short GLushort;
typedef int GLint;
typedef unsigned int GLuint;
typedef int GLclampx;
typedef int GLsizei;
typedef float GLfloat;
typedef float GLclampf;
typedef double GLdouble;
typedef double GLclampd;
typedef char GLchar;
typedef char GLcharARB;
typedef unsigned int GLhandleARB;  // Linux: unsigned int, not a pointer
typedef unsigned short GLhalfNV;
typedef int GLfixed;
typedef ptrdiff_t GLintptr;
typedef ptrdiff_t GLsizeiptr;
typedef ptrdiff_t GLintptrARB;
typedef ptrdiff_t GLsizeiptrARB;
typedef int64_t GLint64;
typedef uint64_t GLuint64;
typedef int64_t GLint64EXT;
typedef uint64_t GLuint64EXT;
typedef struct __GLsync* GLsync;
typedef void* GLeglImageOES;
typedef void* GLeglClientBufferEXT;
typedef GLintptr GLvdpauSurfaceNV;
typedef void (*GLDEBUGPROC)(GLenum, GLenum, GLuint, GLenum, GLsizei, const GLchar*, const void*);
typedef GLDEBUGPROC GLDEBUGPROCARB;
typedef GLDEBUGPROC GLDEBUGPROCKHR;
typedef void (*GLDEBUGPROCAMD)(GLuint, GLenum, GLenum, GLsizei, const GLchar*, void*);
typedef void (*GLVULKANPROCNV)(void);
struct _cl_context;
struct _cl_event;

// GLX and X11.
typedef struct _XDisplay Display;
typedef unsigned long XID;
typedef XID Window;
typedef XID Pixmap;
typedef XID Font;
typedef XID Colormap;
typedef int Bool;
typedef int Status;
typedef struct { void* visual; unsigned long visualid; int screen, depth, c_class; unsigned long red_mask, green_mask, blue_mask; int colormap_size, bits_per_rgb; } XVisualInfo;
typedef struct __GLXcontextRec* GLXContext;
typedef XID GLXDrawable;
typedef XID GLXPixmap;
typedef XID GLXWindow;
typedef XID GLXPbuffer;
typedef XID GLXContextID;
typedef struct __GLXFBConfigRec* GLXFBConfig;
typedef struct __GLXFBConfigRec* GLXFBConfigSGIX;
typedef XID GLXPbufferSGIX;
typedef XID GLXVideoCaptureDeviceNV;
typedef unsigned int GLXVideoDeviceNV;
typedef XID GLXVideoSourceSGIX;
typedef struct { char pipeName[80]; int networkId; } GLXHyperpipeNetworkSGIX;
typedef struct { char pipeName[80]; int channel; unsigned int participationType; int timeSlice; } GLXHyperpipeConfigSGIX;
typedef void (*__GLXextFuncPtr)(void);
// SGI digital-media types: opaque here; only pointers to them cross the ABI
// except DMbuffer, VLServer, VLPath, VLNode, which are pointer-sized handles.
typedef struct _DMparams DMparams;
typedef void* DMbuffer;
typedef void* VLServer;
typedef void* VLPath;
typedef void* VLNode;
