// Which names a style may give its params and textures: they become GLSL
// names in every shader of the style (vk/ #defines each param's name).
#include "styles/names.h"

#include <cctype>

namespace restyle::styles {

namespace {

bool isGlslIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

// GLSL 4.50 keywords and reserved words a shader could not use as a name.
bool isGlslKeyword(const std::string& s) {
  static const char* const kWords[] = {
      "attribute", "const",       "uniform",        "varying",   "buffer",        "shared",
      "coherent",  "volatile",    "restrict",       "readonly",  "writeonly",     "atomic_uint",
      "layout",    "centroid",    "flat",           "smooth",    "noperspective", "patch",
      "sample",    "break",       "continue",       "do",        "for",           "while",
      "switch",    "case",        "default",        "if",        "else",          "subroutine",
      "in",        "out",         "inout",          "float",     "double",        "int",
      "void",      "bool",        "true",           "false",     "invariant",     "precise",
      "discard",   "return",      "mat2",           "mat3",      "mat4",          "dmat2",
      "dmat3",     "dmat4",       "vec2",           "vec3",      "vec4",          "ivec2",
      "ivec3",     "ivec4",       "bvec2",          "bvec3",     "bvec4",         "dvec2",
      "dvec3",     "dvec4",       "uint",           "uvec2",     "uvec3",         "uvec4",
      "lowp",      "mediump",     "highp",          "precision", "sampler1D",     "sampler2D",
      "sampler3D", "samplerCube", "sampler2DArray", "struct",    "common",        "partition",
      "active",    "asm",         "class",          "union",     "enum",          "typedef",
      "template",  "this",        "resource",       "goto",      "inline",        "noinline",
      "public",    "static",      "extern",         "external",  "interface",     "long",
      "short",     "half",        "fixed",          "unsigned",  "superp",        "input",
      "output",    "filter",      "sizeof",         "cast",      "namespace",     "using",
      "main"};
  for (const char* w : kWords)
    if (s == w) return true;
  return false;
}

// A param #defined under a built-in function's name would break every call
// of the function.
bool isGlslBuiltinFunction(const std::string& s) {
  static const char* const kFunctions[] = {"radians",
                                           "degrees",
                                           "sin",
                                           "cos",
                                           "tan",
                                           "asin",
                                           "acos",
                                           "atan",
                                           "sinh",
                                           "cosh",
                                           "tanh",
                                           "asinh",
                                           "acosh",
                                           "atanh",
                                           "pow",
                                           "exp",
                                           "log",
                                           "exp2",
                                           "log2",
                                           "sqrt",
                                           "inversesqrt",
                                           "abs",
                                           "sign",
                                           "floor",
                                           "trunc",
                                           "round",
                                           "roundEven",
                                           "ceil",
                                           "fract",
                                           "mod",
                                           "modf",
                                           "min",
                                           "max",
                                           "clamp",
                                           "mix",
                                           "step",
                                           "smoothstep",
                                           "isnan",
                                           "isinf",
                                           "floatBitsToInt",
                                           "floatBitsToUint",
                                           "intBitsToFloat",
                                           "uintBitsToFloat",
                                           "fma",
                                           "frexp",
                                           "ldexp",
                                           "packUnorm2x16",
                                           "packSnorm2x16",
                                           "packUnorm4x8",
                                           "packSnorm4x8",
                                           "unpackUnorm2x16",
                                           "unpackSnorm2x16",
                                           "unpackUnorm4x8",
                                           "unpackSnorm4x8",
                                           "packHalf2x16",
                                           "unpackHalf2x16",
                                           "length",
                                           "distance",
                                           "dot",
                                           "cross",
                                           "normalize",
                                           "faceforward",
                                           "reflect",
                                           "refract",
                                           "matrixCompMult",
                                           "outerProduct",
                                           "transpose",
                                           "determinant",
                                           "inverse",
                                           "lessThan",
                                           "lessThanEqual",
                                           "greaterThan",
                                           "greaterThanEqual",
                                           "equal",
                                           "notEqual",
                                           "any",
                                           "all",
                                           "not",
                                           "uaddCarry",
                                           "usubBorrow",
                                           "umulExtended",
                                           "imulExtended",
                                           "bitfieldExtract",
                                           "bitfieldInsert",
                                           "bitfieldReverse",
                                           "bitCount",
                                           "findLSB",
                                           "findMSB",
                                           "texture",
                                           "textureSize",
                                           "textureQueryLod",
                                           "textureQueryLevels",
                                           "textureSamples",
                                           "textureLod",
                                           "textureOffset",
                                           "texelFetch",
                                           "texelFetchOffset",
                                           "textureProj",
                                           "textureProjOffset",
                                           "textureLodOffset",
                                           "textureProjLod",
                                           "textureProjLodOffset",
                                           "textureGrad",
                                           "textureGradOffset",
                                           "textureProjGrad",
                                           "textureProjGradOffset",
                                           "textureGather",
                                           "textureGatherOffset",
                                           "textureGatherOffsets",
                                           "dFdx",
                                           "dFdy",
                                           "dFdxFine",
                                           "dFdyFine",
                                           "dFdxCoarse",
                                           "dFdyCoarse",
                                           "fwidth",
                                           "fwidthFine",
                                           "fwidthCoarse",
                                           "interpolateAtCentroid",
                                           "interpolateAtSample",
                                           "interpolateAtOffset",
                                           "noise1",
                                           "noise2",
                                           "noise3",
                                           "noise4",
                                           "EmitVertex",
                                           "EndPrimitive",
                                           "EmitStreamVertex",
                                           "EndStreamPrimitive",
                                           "barrier",
                                           "memoryBarrier",
                                           "groupMemoryBarrier",
                                           "subpassLoad"};
  for (const char* f : kFunctions)
    if (s == f) return true;
  return false;
}

}  // namespace

std::string glslNameProblem(const std::string& name) {
  if (!isGlslIdentifier(name)) return "is not a GLSL identifier (letters, digits and '_', not starting with a digit)";
  if (name.rfind("rs", 0) == 0 || name.rfind("gl_", 0) == 0)
    return "is reserved (names starting with 'rs' or 'gl_' belong to the renderer)";
  if (name.find("__") != std::string::npos) return "is reserved (GLSL reserves names containing '__')";
  if (isGlslKeyword(name)) return "is a GLSL keyword";
  if (isGlslBuiltinFunction(name)) return "is the name of a GLSL built-in function";
  return {};
}

}  // namespace restyle::styles
