// What a .rsf frame carries besides its Stream, from format version 4: a
// list of tagged chunks after the frame's arrays.
//
// Layout (little-endian): u32 chunk count, then each chunk: u32 tag, u32
// reserved (0), u64 payload size, the payload. Each kind appears at most
// once, in the order the writer writes them (kChunkOrder below); an
// unknown tag, a repeated or misordered one, a non-zero reserved word or a
// payload larger than the bytes left is refused, so that writing what was
// read gives the same bytes. The kinds, each in its own file:
//   "IMAG" the program's own image of the frame (rsf_image.h)
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/rsf_image.h"

namespace restyle::scene {

struct FrameExtras {
  FrameImage image;  // empty when the frame has none
  bool empty() const { return image.empty(); }
};

// Appends the chunk list of extras (a count of 0 when it holds nothing).
void writeFrameChunks(const FrameExtras& extras, std::vector<uint8_t>& out);

// Parses the chunk list at data (size bytes left in the file) into extras
// and sets used to the bytes it took; false with a reason in why.
bool readFrameChunks(const uint8_t* data, size_t size, FrameExtras& extras, size_t& used, std::string& why);

}  // namespace restyle::scene
