#include "scene/info.h"

#include <array>

namespace restyle::scene {

nlohmann::json frameJson(const Stream& s, const Frame& f, bool with_stream) {
  const StreamStats st = statsOf(s);
  nlohmann::json prims = nlohmann::json::object(), sources = nlohmann::json::object();
  for (uint32_t p = 0; p < kPrimitiveCount; ++p) prims[primitiveName(Primitive(p))] = st.primitives[p];
  for (uint32_t k = 0; k < kSourceKindCount; ++k) sources[sourceKindName(SourceKind(k))] = st.batches_by_source[k];
  auto when = [&](uint32_t need, uint64_t value) -> nlohmann::json {
    return (f.computed & need) ? nlohmann::json(value) : nlohmann::json(nullptr);
  };
  nlohmann::json computed = nlohmann::json::array(), times = nlohmann::json::object(), ids = nlohmann::json::array();
  for (uint32_t k = 0; k < kNeedCount; ++k)
    if (f.computed & (1u << k)) computed.push_back(needName(k));
  for (const auto& t : f.times) times[t.step] = t.ms;
  for (const auto& o : f.objects) ids.push_back(o.id);
  nlohmann::json j = {{"frame", s.frame},
                      {"context", s.context},
                      {"end", frameEndName(s.end)},
                      {"clear_color", s.cleared ? nlohmann::json(s.clear_color) : nlohmann::json(nullptr)},
                      {"batches", st.batches},
                      {"vertices", when(kNeedLocations, f.vertices.size())},
                      {"locations", when(kNeedLocations, f.locations.size())},
                      {"triangles", when(kNeedLocations, f.triangles.size())},
                      {"degenerate", when(kNeedLocations, f.degenerate)},
                      {"dropped", when(kNeedLocations, f.dropped)},
                      {"lines", when(kNeedLocations, f.segments.size())},
                      {"points", when(kNeedLocations, f.points.size())},
                      {"edges", when(kNeedEdges, f.edges.size())},
                      {"boundary", when(kNeedEdges, f.boundary)},
                      {"nonmanifold", when(kNeedEdges, f.nonmanifold)},
                      {"silhouettes", when(kNeedSilhouettes, f.silhouettes)},
                      {"creases", when(kNeedCreases, f.creases)},
                      {"objects", when(kNeedObjects, f.objects.size())},
                      {"object_ids", (f.computed & kNeedObjects) ? ids : nlohmann::json(nullptr)},
                      {"cache_hits", f.cache_hits},
                      {"computed", computed},
                      {"times_ms", times},
                      {"stream_vertices", st.vertices},
                      {"primitives", prims},
                      {"sources", sources},
                      {"distinct_transforms", st.distinct_transforms},
                      {"distinct_modelviews", st.distinct_modelviews},
                      {"distinct_states", st.distinct_states}};
  nlohmann::json not_captured = nlohmann::json::object();
  for (uint32_t r = 0; r < kNotCapturedCount; ++r)
    if (s.not_captured.draws[r]) not_captured[notCapturedName(NotCaptured(r))] = s.not_captured.draws[r];
  j["draws_not_captured"] = s.not_captured.total();
  j["vertices_not_captured"] = s.not_captured.vertices;
  j["not_captured"] = std::move(not_captured);
  // How each batch's (and object's) eye space was found.
  nlohmann::json eye = nlohmann::json::object(), object_eye = nlohmann::json::array();
  std::array<uint64_t, kEyeSpaceCount> by{};
  for (const auto& b : s.batches) by[uint32_t(b.eye_space)]++;
  for (uint32_t e = 0; e < kEyeSpaceCount; ++e)
    if (by[e]) eye[eyeSpaceName(EyeSpace(e))] = by[e];
  for (const auto& o : f.objects)
    object_eye.push_back(o.first_batch < s.batches.size() ? eyeSpaceName(s.batches[o.first_batch].eye_space) : "?");
  // The textures the frame samples, with the bytes their texels take.
  nlohmann::json textures = nlohmann::json::array();
  uint64_t texture_bytes = 0;
  for (const ProgramTexture& t : s.textures) {
    texture_bytes += t.rgba ? t.rgba->size() : 0;
    textures.push_back({{"name", t.name}, {"version", t.version}, {"width", t.width}, {"height", t.height},
                        {"base_format", textureFormatName(t.base_format)}});
  }
  j["textures"] = std::move(textures);
  j["texture_bytes"] = texture_bytes;
  j["eye_space"] = std::move(eye);
  j["object_eye_space"] = (f.computed & kNeedObjects) ? object_eye : nlohmann::json(nullptr);
  if (const std::string why = emptyReason(s); !why.empty()) {
    j["empty"] = true;
    j["empty_reason"] = why;
  }
  if (!with_stream) return j;
  nlohmann::json batches = nlohmann::json::array();
  for (const auto& b : s.batches) {
    batches.push_back({{"primitive", primitiveName(b.primitive)},
                       {"vertices", b.vertex_count},
                       {"indices", b.index_count},
                       {"attribs", b.attribs},
                       {"transform", b.transform},
                       {"state", b.state},
                       {"texture", b.state < s.states.size() ? stateTexture(s.states[b.state]) : 0u},
                       {"texture_unit", b.state < s.states.size() ? stateTextureUnit(s.states[b.state]) : 0u},
                       {"source", {{"kind", sourceKindName(b.source.kind)}, {"id", b.source.id}, {"version", b.source.version}}}});
  }
  nlohmann::json modelviews = nlohmann::json::array();
  for (const auto& t : s.transforms) modelviews.push_back(t.modelview);
  j["transforms"] = std::move(modelviews);
  j["batch_list"] = std::move(batches);
  return j;
}

}  // namespace restyle::scene
