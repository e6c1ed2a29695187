// .rsf capture files: the Streams of chosen frames.
//
// Layout (little-endian): an 8-byte magic "RESTYLE\x1a", a u32 format version
// (kRsfVersion), a u32 frame count, then each frame: a u32 tag "FRAM", the
// stream's frame number (u64), context (u32), end reason (u32), from version
// 2 the clear colour (4 f32, RGBA) and the cleared flag (u32, 0 or 1), from
// version 3 the draws not captured (a u32 per NotCaptured reason, then the
// u64 vertex count), five u64 counts (batches, transforms, states, floats,
// indices) and the arrays; a batch's eye space is the first byte of its
// padding from version 3. A version 1 frame header is 60 bytes, a version 2
// one 80, a version 3 one 108. From version 4 a state is the whole
// RenderState (texture environment, alpha test; 1084 bytes before), the
// frame's textures follow its indices (scene/rsf_io.h, each version's texels
// once per file), and then its chunk list (rsf_chunks.h: the program's own
// image, ...).
//
// The writer writes version 4. The loader reads versions 1 to 4; a version 1
// frame loads with clear_color zero and cleared false, a version 1 or 2 one
// with no draws not captured, one before version 4 with no textures, GL's
// default texture environment and alpha test, and no chunks. Every count and offset
// is checked on load against the bytes that remain and against the stream's
// own arrays (scene::validate), so a damaged or truncated file is refused
// with a reason and never read out of bounds.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <unordered_set>
#include <vector>

#include "scene/rsf_chunks.h"
#include "scene/stream.h"

namespace restyle::scene {

// The version the writer writes; the loader also reads the older ones, from
// kRsfOldestVersion.
constexpr uint32_t kRsfVersion = 4;
constexpr uint32_t kRsfOldestVersion = 1;

// Appends the serialized form of one stream to out, in the frame layout of
// the given version (kRsfOldestVersion..kRsfVersion; version 1 leaves out the
// clear colour, 1 and 2 the draws not captured, 1 to 3 the textures and
// chunks). Only tests and the fuzzer write old versions. extras (may be
// null: no chunks) are written from version 4; texels_written (may be
// null: all texels written) holds the texture versions whose texels an
// earlier frame of the same file has, and gets this frame's.
void serializeStream(const Stream& s, std::vector<uint8_t>& out, uint32_t version = kRsfVersion,
                     const FrameExtras* extras = nullptr, std::unordered_set<uint64_t>* texels_written = nullptr);

// Parses a whole capture held in memory. On success fills frames and returns
// true; on failure returns false with a one-line reason in error and leaves
// frames empty. data may be null when size is 0. extras, when not null, gets
// each frame's chunks (one per frame; empty ones before version 4).
bool parseCapture(const uint8_t* data, size_t size, std::vector<Stream>& frames, std::string& error,
                  std::vector<FrameExtras>* extras = nullptr);

// Reads and parses a capture file; error names the file's problem.
bool loadCapture(const std::string& path, std::vector<Stream>& frames, std::string& error,
                 std::vector<FrameExtras>* extras = nullptr);

// Writes a capture frame by frame: open() creates PATH.tmp.PID, append() adds
// frames, finish() fills in the frame count, flushes and renames the file to
// PATH, so a crash never leaves half a file at PATH. abandon() removes the
// temporary file. Not thread-safe: callers serialize access.
class CaptureWriter {
 public:
  CaptureWriter() = default;
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;
  ~CaptureWriter();

  bool open(const std::string& path, std::string& error);
  // extras: the frame's chunks (may be null: none).
  bool append(const Stream& s, std::string& error, const FrameExtras* extras = nullptr);
  bool finish(std::string& error);
  void abandon();
  bool isOpen() const { return file_ != nullptr; }
  uint32_t frames() const { return frames_; }

 private:
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  uint32_t frames_ = 0;
  std::vector<uint8_t> buffer_;
  std::unordered_set<uint64_t> texels_written_;  // texture versions whose texels the file holds
};

// Convenience: writes all frames with a CaptureWriter.
bool saveCapture(const std::string& path, const std::vector<Stream>& frames, std::string& error);

}  // namespace restyle::scene
