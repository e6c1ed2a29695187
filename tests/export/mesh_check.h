// Checks on exported meshes, written in the test because Khronos' glTF
// validator is not in Debian: the glTF 2.0 spec's rules on a file's JSON
// and buffers (and the GLB container), and the Euler characteristic of
// closed connected components.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace restyle::exporter::testing {

// Problems found in a .glb or .gltf file (empty when none), by the rules of
// the glTF 2.0 spec: asset.version, buffers and their lengths, bufferView
// ranges, strides and targets, accessor component types and types per
// attribute, alignment, ranges against their views, POSITION min/max
// present and equal to the data, unit NORMALs, COLOR_0 in [0, 1], index
// accessors in range of their vertices and multiples of the primitive's
// size, materials, node matrices (16 numbers, affine, invertible), camera
// parameters, scene node references, extensionsUsed, and for .glb the
// header, chunk types, lengths and 4-byte padding.
std::vector<std::string> validateGltfFile(const std::string& path);

// One connected component (faces joined through shared edges) of a
// triangle mesh given by vertex ids.
struct Component {
  bool closed = false;   // every edge has exactly two faces
  int64_t euler = 0;     // V - E + F of the component
  uint64_t faces = 0;
  bool operator<(const Component& o) const {
    return closed != o.closed ? closed < o.closed : euler != o.euler ? euler < o.euler : faces < o.faces;
  }
  bool operator==(const Component& o) const = default;
};
// Triangles with fewer than three distinct ids are skipped. Sorted.
std::vector<Component> components(const std::vector<std::array<uint32_t, 3>>& triangles);

// Vertex ids for positions: equal float bits share an id.
std::vector<uint32_t> weldExact(const std::vector<std::array<float, 3>>& positions);

std::string readFile(const std::string& path);

}  // namespace restyle::exporter::testing
