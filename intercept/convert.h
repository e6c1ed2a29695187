// Attribute type conversion: every GL data type to float, normalized types
// scaled as the GL 2.1 specification (table 2.9) and Mesa's compatibility
// profile do: unsigned c -> c / (2^b - 1), signed c -> (2c + 1) / (2^b - 1).
#pragma once

#include <cstdint>
#include <cstring>

namespace restyle::intercept {

// GL type enums.
enum : uint32_t {
  kGlByte = 0x1400, kGlUnsignedByte = 0x1401, kGlShort = 0x1402, kGlUnsignedShort = 0x1403,
  kGlInt = 0x1404, kGlUnsignedInt = 0x1405, kGlFloat = 0x1406, kGl2Bytes = 0x1407,
  kGl3Bytes = 0x1408, kGl4Bytes = 0x1409, kGlDouble = 0x140A, kGlHalfFloat = 0x140B,
  kGlBgra = 0x80E1,
};

inline float normalized(uint8_t c) { return float(c) / 255.0f; }
inline float normalized(int8_t c) { return (2.0f * float(c) + 1.0f) / 255.0f; }
inline float normalized(uint16_t c) { return float(c) / 65535.0f; }
inline float normalized(int16_t c) { return (2.0f * float(c) + 1.0f) / 65535.0f; }
inline float normalized(uint32_t c) { return float(double(c) / 4294967295.0); }
inline float normalized(int32_t c) { return float((2.0 * double(c) + 1.0) / 4294967295.0); }
inline float normalized(float c) { return c; }
inline float normalized(double c) { return float(c); }

// Bytes per component of a GL type, 0 for types that are not component types.
inline uint32_t typeSize(uint32_t type) {
  switch (type) {
    case kGlByte: case kGlUnsignedByte: return 1;
    case kGlShort: case kGlUnsignedShort: case kGlHalfFloat: return 2;
    case kGlInt: case kGlUnsignedInt: case kGlFloat: return 4;
    case kGlDouble: return 8;
    default: return 0;
  }
}

float halfToFloat(uint16_t h);

// Reads component i of an array element of this type at p (unaligned reads
// are fine), normalized or not. type must have a non-zero typeSize.
inline float readComponent(const uint8_t* p, uint32_t type, uint32_t i, bool normalize) {
  switch (type) {
    case kGlByte: { int8_t v; std::memcpy(&v, p + i, 1); return normalize ? normalized(v) : float(v); }
    case kGlUnsignedByte: { uint8_t v = p[i]; return normalize ? normalized(v) : float(v); }
    case kGlShort: { int16_t v; std::memcpy(&v, p + 2 * i, 2); return normalize ? normalized(v) : float(v); }
    case kGlUnsignedShort: { uint16_t v; std::memcpy(&v, p + 2 * i, 2); return normalize ? normalized(v) : float(v); }
    case kGlInt: { int32_t v; std::memcpy(&v, p + 4 * i, 4); return normalize ? normalized(v) : float(v); }
    case kGlUnsignedInt: { uint32_t v; std::memcpy(&v, p + 4 * i, 4); return normalize ? normalized(v) : float(v); }
    case kGlFloat: { float v; std::memcpy(&v, p + 4 * i, 4); return v; }
    case kGlDouble: { double v; std::memcpy(&v, p + 8 * i, 8); return float(v); }
    case kGlHalfFloat: { uint16_t v; std::memcpy(&v, p + 2 * i, 2); return halfToFloat(v); }
    default: return 0.0f;
  }
}

}  // namespace restyle::intercept
