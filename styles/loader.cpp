// The style-file loader: TOML (toml++) to a validated Style, and the needs
// a style's passes imply. The format is documented in style.h and, for style
// authors, in styles/README.md; every rule checked here is listed there.
//
// Every problem is reported with the line of the node it is about (toml++
// keeps the source region of each key and value). Validation stops at the
// first problem: a private exception carries it up to loadStyle, which is
// the only way out of this file.
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>

#include "scene/frame.h"
#include "shaders/frame_layout.h"
#include "styles/names.h"
#include "styles/style.h"

namespace restyle::styles {

namespace fs = std::filesystem;

std::string LoadError::str() const {
  if (line > 0) return file + ":" + std::to_string(line) + ": " + message;
  return file + ": " + message;
}

namespace {

struct Failure {
  int line;
  std::string message;
};

[[noreturn]] void fail(int line, std::string message) { throw Failure{line, std::move(message)}; }

int lineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }
int lineOf(const toml::key& k) { return static_cast<int>(k.source().begin.line); }

const char* typeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string joined(const std::vector<std::string_view>& names) {
  std::string s;
  for (auto n : names) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

// One table being read: its keys are checked against the known ones (in
// file order, so the first unknown key in the file is the one reported),
// and each getter names the table in its messages ("in [[pass]] 'fill'").
class Table {
 public:
  // line: where "missing key" errors point; the root table is the file as
  // a whole (0), not its first line.
  Table(const toml::table& t, std::string where, int line = -1)
      : t_(t), where_(std::move(where)), line_(line < 0 ? lineOf(t) : line) {}

  const toml::table& table() const { return t_; }
  const std::string& where() const { return where_; }
  int line() const { return line_; }

  void allowOnly(const std::vector<std::string_view>& known) const {
    std::vector<std::pair<int, std::string_view>> keys;
    for (auto&& [k, v] : t_) keys.emplace_back(lineOf(k), k.str());
    std::stable_sort(keys.begin(), keys.end(), [](auto& a, auto& b) { return a.first < b.first; });
    for (auto& [line, k] : keys)
      if (std::find(known.begin(), known.end(), k) == known.end())
        fail(line, "unknown key '" + std::string(k) + "' " + where_ + " (known keys: " + joined(known) + ")");
  }

  const toml::node* find(std::string_view key) const { return t_.get(key); }

  // The line of a key's value, or of the table when the key is absent.
  int lineOfKey(std::string_view key) const {
    const toml::node* n = find(key);
    return n ? lineOf(*n) : line();
  }

  const toml::node& require(std::string_view key) const {
    const toml::node* n = find(key);
    if (!n) fail(line(), "missing required key '" + std::string(key) + "' " + where_);
    return *n;
  }

  [[noreturn]] void wrongType(std::string_view key, const toml::node& n, const char* expected) const {
    fail(lineOf(n), "'" + std::string(key) + "' " + where_ + " must be " + expected + ", not " + typeName(n));
  }

  std::optional<std::string> string(std::string_view key, bool required = false) const {
    const toml::node* n = required ? &require(key) : find(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) wrongType(key, *n, "a string");
    return std::string(n->as_string()->get());
  }

  std::optional<bool> boolean(std::string_view key) const {
    const toml::node* n = find(key);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) wrongType(key, *n, "a boolean");
    return n->as_boolean()->get();
  }

  std::optional<double> number(std::string_view key) const {
    const toml::node* n = find(key);
    if (!n) return std::nullopt;
    return numberOf(key, *n);
  }

  double numberOf(std::string_view key, const toml::node& n) const {
    if (!n.is_number()) wrongType(key, n, "a number");
    const double v = n.value<double>().value_or(0.0);
    if (!std::isfinite(v)) fail(lineOf(n), "'" + std::string(key) + "' " + where_ + " must be finite");
    return v;
  }

  std::optional<int64_t> integer(std::string_view key, int64_t lo, int64_t hi) const {
    const toml::node* n = find(key);
    if (!n) return std::nullopt;
    if (!n->is_integer()) wrongType(key, *n, "an integer");
    const int64_t v = n->as_integer()->get();
    if (v < lo || v > hi)
      fail(lineOf(*n), "'" + std::string(key) + "' " + where_ + " is " + std::to_string(v) + ", outside " +
                           std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  }

  // One of the given words; the result is its index.
  std::optional<size_t> choice(std::string_view key, const std::vector<std::string_view>& words) const {
    auto s = string(key);
    if (!s) return std::nullopt;
    for (size_t i = 0; i < words.size(); ++i)
      if (*s == words[i]) return i;
    fail(lineOfKey(key),
         "'" + std::string(key) + "' " + where_ + " is \"" + *s + "\"; expected one of " + joined(words));
  }

  // A colour: an array of 3 (alpha 1) or 4 numbers in [0, 1].
  std::array<float, 4> colorOf(std::string_view key, const toml::node& n) const {
    const toml::array* a = n.as_array();
    if (!a) wrongType(key, n, "an array of 3 or 4 numbers (RGB or RGBA)");
    if (a->size() != 3 && a->size() != 4)
      fail(lineOf(n), "'" + std::string(key) + "' " + where_ + " has " + std::to_string(a->size()) +
                          " components; a colour has 3 (RGB) or 4 (RGBA)");
    std::array<float, 4> c{0, 0, 0, 1};
    for (size_t i = 0; i < a->size(); ++i) {
      const double v = numberOf(key, *a->get(i));
      if (v < 0 || v > 1)
        fail(lineOf(*a->get(i)),
             "'" + std::string(key) + "' " + where_ + ": colour component " + num(v) + " is outside [0, 1]");
      c[i] = static_cast<float>(v);
    }
    return c;
  }

 private:
  const toml::table& t_;
  std::string where_;
  int line_;
};

const toml::table& tableOf(const toml::node& n, const std::string& what) {
  if (!n.is_table()) fail(lineOf(n), what + " must be a table, not " + typeName(n));
  return *n.as_table();
}

// ---------------------------------------------------------------------------
// Names.

// Params and textures become GLSL names in the generated shader prelude.
void checkShaderName(const std::string& kind, const std::string& name, int line) {
  if (std::string why = glslNameProblem(name); !why.empty()) fail(line, kind + " name '" + name + "' " + why);
}

bool isStyleName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) return false;
  return true;
}

// ---------------------------------------------------------------------------
// [params]

constexpr std::string_view kParamTypes[] = {"float", "int", "bool", "vec2", "vec3", "vec4", "color"};

uint32_t componentsOf(ParamType t) {
  switch (t) {
    case ParamType::Vec2:
      return 2;
    case ParamType::Vec3:
      return 3;
    case ParamType::Vec4:
    case ParamType::Color:
      return 4;
    default:
      return 1;
  }
}

// A value of a param's type: a number (float), an integer (int, within the
// range a float holds exactly), a boolean, or an array of n numbers. For
// min and max of a vector, one number stands for every component.
std::array<float, 4> paramValue(const Table& t, std::string_view key, const toml::node& n, ParamType type,
                                bool is_bound) {
  std::array<float, 4> v{};
  switch (type) {
    case ParamType::Float:
      v[0] = static_cast<float>(t.numberOf(key, n));
      break;
    case ParamType::Int: {
      if (!n.is_integer()) t.wrongType(key, n, "an integer");
      const int64_t i = n.as_integer()->get();
      if (i < -(1 << 24) || i > (1 << 24))
        fail(lineOf(n),
             "'" + std::string(key) + "' " + t.where() + " is " + std::to_string(i) + ", outside -16777216..16777216");
      v[0] = static_cast<float>(i);
      break;
    }
    case ParamType::Bool:
      if (!n.is_boolean()) t.wrongType(key, n, "a boolean");
      v[0] = n.as_boolean()->get() ? 1.0f : 0.0f;
      break;
    case ParamType::Color:
      v = t.colorOf(key, n);
      break;
    default: {
      const uint32_t count = componentsOf(type);
      if (is_bound && n.is_number()) {
        const float x = static_cast<float>(t.numberOf(key, n));
        for (uint32_t i = 0; i < count; ++i) v[i] = x;
        break;
      }
      const toml::array* a = n.as_array();
      const std::string expected = "an array of " + std::to_string(count) + " numbers";
      if (!a) t.wrongType(key, n, is_bound ? (expected + " or a number").c_str() : expected.c_str());
      if (a->size() != count)
        fail(lineOf(n), "'" + std::string(key) + "' " + t.where() + " has " + std::to_string(a->size()) +
                            " components, expected " + std::to_string(count));
      for (uint32_t i = 0; i < count; ++i) v[i] = static_cast<float>(t.numberOf(key, *a->get(i)));
    }
  }
  return v;
}

Param readParam(const std::string& name, const toml::node& node, int key_line) {
  checkShaderName("param", name, key_line);
  const Table t(tableOf(node, "param '" + name + "'"), "in param '" + name + "'");
  t.allowOnly({"type", "default", "min", "max", "description"});
  Param p;
  p.name = name;
  p.line = key_line;
  const std::string type = *t.string("type", true);
  const auto it = std::find(std::begin(kParamTypes), std::end(kParamTypes), type);
  if (it == std::end(kParamTypes))
    fail(t.lineOfKey("type"),
         "'type' " + t.where() + " is \"" + type + "\"; expected one of float, int, bool, vec2, vec3, vec4, color");
  p.type = static_cast<ParamType>(it - std::begin(kParamTypes));
  p.description = t.string("description").value_or("");
  p.value = paramValue(t, "default", t.require("default"), p.type, false);

  const bool bounded = p.type != ParamType::Bool && p.type != ParamType::Color;
  for (const char* bound : {"min", "max"}) {
    const toml::node* n = t.find(bound);
    if (!n) continue;
    if (!bounded)
      fail(lineOf(*n), std::string("'") + bound + "' " + t.where() + " is not allowed for type " + type +
                           (p.type == ParamType::Color ? " (colours are always in [0, 1])" : ""));
    (bound[1] == 'i' ? p.min : p.max) = paramValue(t, bound, *n, p.type, true);
    (bound[1] == 'i' ? p.has_min : p.has_max) = true;
  }
  if (p.type == ParamType::Color) {
    p.min = {0, 0, 0, 0};
    p.max = {1, 1, 1, 1};
    p.has_min = p.has_max = true;
  }
  const uint32_t count = componentsOf(p.type);
  const int default_line = t.lineOfKey("default");
  for (uint32_t i = 0; i < count; ++i) {
    const std::string c = count > 1 ? " (component " + std::to_string(i) + ")" : "";
    if (p.has_min && p.has_max && p.min[i] > p.max[i])
      fail(t.lineOfKey("min"),
           "min " + num(p.min[i]) + " of param '" + name + "' is above its max " + num(p.max[i]) + c);
    if (p.has_min && p.value[i] < p.min[i])
      fail(default_line,
           "default " + num(p.value[i]) + " of param '" + name + "' is below its min " + num(p.min[i]) + c);
    if (p.has_max && p.value[i] > p.max[i])
      fail(default_line,
           "default " + num(p.value[i]) + " of param '" + name + "' is above its max " + num(p.max[i]) + c);
  }
  return p;
}

// ---------------------------------------------------------------------------
// [textures]

TextureSpec readTexture(const std::string& name, const toml::node& node, int key_line) {
  checkShaderName("texture", name, key_line);
  const Table t(tableOf(node, "texture '" + name + "'"), "in texture '" + name + "'");
  TextureSpec s;
  s.name = name;
  s.line = key_line;
  t.require("kind");
  const size_t kind = *t.choice("kind", {"ramp", "tam", "paper"});
  s.kind = static_cast<TextureKind>(kind);
  switch (s.kind) {
    case TextureKind::Ramp:
      t.allowOnly({"kind", "colors", "size", "filter"});
      break;
    case TextureKind::ToneArtMap:
      t.allowOnly({"kind", "tones", "size", "seed", "filter"});
      break;
    case TextureKind::Paper:
      t.allowOnly({"kind", "size", "seed", "strength", "filter"});
      break;
  }

  if (s.kind == TextureKind::Ramp) {
    const toml::node& n = t.require("colors");
    const toml::array* a = n.as_array();
    if (!a) t.wrongType("colors", n, "an array of colours");
    if (a->size() < 2)
      fail(lineOf(n),
           "'colors' " + t.where() + " has " + std::to_string(a->size()) + " colour(s); a ramp needs at least 2");
    if (a->size() > 256) fail(lineOf(n), "'colors' " + t.where() + " has more than 256 colours");
    for (const toml::node& c : *a) s.colors.push_back(t.colorOf("colors", c));
  }

  const int64_t max_size = s.kind == TextureKind::ToneArtMap ? 1024 : 4096;
  if (auto size = t.integer("size", 16, max_size)) {
    if (*size & (*size - 1))
      fail(t.lineOfKey("size"), "'size' " + t.where() + " is " + std::to_string(*size) +
                                    ", not a power of two (16, 32, ... " + std::to_string(max_size) + ")");
    s.size = static_cast<uint32_t>(*size);
  }
  if (auto tones = t.integer("tones", 2, 8)) s.tones = static_cast<uint32_t>(*tones);
  if (auto seed = t.integer("seed", 0, 0xffffffffll)) s.seed = static_cast<uint32_t>(*seed);
  if (auto strength = t.number("strength")) {
    if (*strength < 0 || *strength > 1)
      fail(t.lineOfKey("strength"), "'strength' " + t.where() + " is " + num(*strength) + ", outside [0, 1]");
    s.strength = static_cast<float>(*strength);
  }
  s.nearest = s.kind == TextureKind::Ramp;
  if (auto filter = t.choice("filter", {"nearest", "linear"})) s.nearest = *filter == 0;
  return s;
}

// ---------------------------------------------------------------------------
// [[pass]]

struct ShaderSearch {
  fs::path style_dir;
  std::vector<std::string> shader_dirs;

  std::string resolve(const Table& t, std::string_view key) const {
    auto name = t.string(key);
    if (!name) return {};
    const int line = t.lineOfKey(key);
    if (name->empty()) fail(line, "'" + std::string(key) + "' " + t.where() + " is empty");
    const fs::path p(*name);
    std::error_code ec;
    auto usable = [&](const fs::path& f) { return fs::exists(f, ec) && !fs::is_directory(f, ec); };
    std::vector<std::string> looked;
    if (p.is_absolute()) {
      if (usable(p)) return fs::weakly_canonical(p, ec).string();
      looked.push_back(p.parent_path().string());
    } else {
      std::vector<fs::path> dirs{style_dir};
      for (const auto& d : shader_dirs) dirs.push_back(fs::absolute(d, ec).lexically_normal());
      for (const auto& d : dirs) {
        if (usable(d / p)) return fs::weakly_canonical(d / p, ec).string();
        looked.push_back(d.string());
      }
    }
    std::string where;
    for (const auto& l : looked) where += (where.empty() ? "" : ", ") + l;
    fail(line, "cannot find shader '" + *name + "' (looked in " + where + ")");
  }

  // The shader named by key, or the built-in `fallback` (looked up in the
  // shader dirs) when the key is absent; line is the pass's, for the error.
  std::string resolveOr(const Table& t, std::string_view key, const char* fallback, int line) const {
    if (t.find(key)) return resolve(t, key);
    std::error_code ec;
    std::string where;
    for (const auto& d : shader_dirs) {
      const fs::path f = fs::absolute(d, ec).lexically_normal() / fallback;
      if (fs::exists(f, ec) && !fs::is_directory(f, ec)) return fs::weakly_canonical(f, ec).string();
      where += (where.empty() ? "" : ", ") + f.parent_path().string();
    }
    fail(line, "cannot find the built-in shader '" + std::string(fallback) + "' for '" + std::string(key) + "' " +
                   t.where() + " (looked in " + where + ")");
  }
};

constexpr std::string_view kSources[] = {"triangles", "edges", "lines", "points", "fullscreen"};

struct EdgeName {
  std::string_view name;
  uint32_t bit;
};
constexpr EdgeName kEdgeNames[] = {{"silhouette", RS_EDGE_SILHOUETTE},
                                   {"crease", RS_EDGE_CREASE},
                                   {"boundary", RS_EDGE_BOUNDARY},
                                   {"nonmanifold", RS_EDGE_NONMANIFOLD},
                                   {"drawn", RS_EDGE_DRAWN}};
constexpr uint32_t kAllEdgeBits =
    RS_EDGE_SILHOUETTE | RS_EDGE_CREASE | RS_EDGE_BOUNDARY | RS_EDGE_NONMANIFOLD | RS_EDGE_DRAWN;

void readEdges(const Table& t, Pass& pass) {
  const toml::node& n = *t.find("edges");
  auto one = [&](const toml::node& e) {
    if (!e.is_string()) t.wrongType("edges", e, "a string (an edge kind or \"all\")");
    const std::string_view s = e.as_string()->get();
    if (s == "all") {
      pass.all_edges = true;
      pass.edge_filter |= kAllEdgeBits;
      return;
    }
    for (const EdgeName& k : kEdgeNames)
      if (s == k.name) {
        pass.edge_filter |= k.bit;
        return;
      }
    fail(lineOf(e), "unknown edge kind '" + std::string(s) + "' " + t.where() +
                        " (known: silhouette, crease, boundary, nonmanifold, drawn, all)");
  };
  if (n.is_string()) {
    one(n);
  } else if (const toml::array* a = n.as_array()) {
    if (a->empty()) fail(lineOf(n), "'edges' " + t.where() + " is empty; name the edges to draw (or \"all\")");
    for (const toml::node& e : *a) one(e);
  } else {
    t.wrongType("edges", n, "an array of edge kinds or \"all\"");
  }
}

// depth_slope: a number of pixels, or a sum of terms as a string, each a
// number, a float param, or a number times a float param:
// "0.5 * line_width + 1".
DepthSlope readDepthSlope(const Table& t, const std::vector<Param>& params) {
  DepthSlope d;
  const toml::node* n = t.find("depth_slope");
  if (!n) return d;
  d.set = true;
  const int line = lineOf(*n);
  const std::string what = "'depth_slope' " + t.where();
  if (n->is_number()) {
    d.constant = static_cast<float>(t.numberOf("depth_slope", *n));
  } else if (n->is_string()) {
    const std::string text(n->as_string()->get());
    size_t at = 0;
    const auto skip = [&] {
      while (at < text.size() && text[at] == ' ') ++at;
    };
    // One factor: a number or a param's slot (returned negated - 1).
    const auto factor = [&](double& value, int64_t& slot) {
      skip();
      const size_t from = at;
      if (at < text.size() && (std::isalpha(static_cast<unsigned char>(text[at])) || text[at] == '_')) {
        while (at < text.size() && (std::isalnum(static_cast<unsigned char>(text[at])) || text[at] == '_')) ++at;
        const std::string name = text.substr(from, at - from);
        auto it = std::find_if(params.begin(), params.end(), [&](const Param& p) { return p.name == name; });
        if (it == params.end()) fail(line, what + " names '" + name + "', which is not a param of this style");
        if (it->type != ParamType::Float)
          fail(line, what + " names '" + name + "', which is not a float param");
        slot = it - params.begin();
        return;
      }
      char* end = nullptr;
      value = std::strtod(text.c_str() + from, &end);
      if (end == text.c_str() + from || !std::isfinite(value))
        fail(line, what + ": expected a number or a float param at '" + text.substr(from) + "' in \"" + text + "\"");
      at = size_t(end - text.c_str());
    };
    bool first = true;
    for (;;) {
      skip();
      if (at == text.size()) {
        if (first) fail(line, what + " is empty");
        break;
      }
      double sign = 1;
      if (!first) {
        if (text[at] != '+' && text[at] != '-')
          fail(line, what + ": expected '+' or '-' at '" + text.substr(at) + "' in \"" + text + "\"");
        sign = text[at] == '-' ? -1 : 1;
        ++at;
      }
      first = false;
      double coef = sign, value = 1;
      int64_t slot = -1, a = -1, b = -1;
      factor(value, a);
      skip();
      if (a < 0) coef *= value;
      if (at < text.size() && text[at] == '*') {
        ++at;
        value = 1;
        factor(value, b);
        if (a >= 0 && b >= 0) fail(line, what + ": a term may name one param only (\"" + text + "\")");
        if (b < 0) coef *= value;
      }
      slot = a >= 0 ? a : b;
      if (slot < 0) d.constant += static_cast<float>(coef);
      else d.terms.push_back({uint32_t(slot), static_cast<float>(coef)});
    }
  } else {
    t.wrongType("depth_slope", *n, "a number or a string (\"0.5 * line_width + 1\")");
  }
  // Its furthest reach either way (each param at the end of its range that
  // pushes furthest) must stay within 1000 pixels.
  for (int dir : {1, -1}) {
    double px = d.constant;
    for (const auto& term : d.terms) {
      const Param& p = params[term.param];
      const bool up = (term.coef > 0) == (dir > 0);
      if (up ? !p.has_max : !p.has_min)
        fail(line, what + " names '" + p.name + "', which has no " + (up ? "max" : "min") +
                       ": the offset must stay within [-1000, 1000] pixels");
      px += term.coef * (up ? p.max[0] : p.min[0]);
    }
    if (std::fabs(px) > 1000)
      fail(line, what + " can reach " + num(px) + " pixels; it must stay within [-1000, 1000]");
  }
  return d;
}

Pass readPass(const toml::node& node, size_t index, const ShaderSearch& search, const std::vector<Param>& params) {
  const std::string numbered = "[[pass]] #" + std::to_string(index + 1);
  const toml::table& tbl = tableOf(node, numbered);
  Pass pass;
  pass.line = lineOf(tbl);
  // The name first, so that every other message can use it.
  {
    const Table named(tbl, "in " + numbered);
    pass.name = *named.string("name", true);
    if (pass.name.empty()) fail(named.lineOfKey("name"), "'name' in " + numbered + " is empty");
  }
  const Table t(tbl, "in [[pass]] '" + pass.name + "'");
  t.allowOnly({"name", "source", "vertex", "geometry", "fragment", "edges", "classify", "depth_test", "depth_write",
               "depth_bias", "depth_slope", "blend", "cull", "repeat", "silhouettes", "target", "program_textures"});

  if (auto s = t.choice("source", std::vector<std::string_view>(std::begin(kSources), std::end(kSources))))
    pass.source = static_cast<Source>(*s);
  const std::string source(kSources[static_cast<size_t>(pass.source)]);

  if (pass.source == Source::Fullscreen) {
    for (const char* key : {"vertex", "geometry"})
      if (const toml::node* n = t.find(key))
        fail(lineOf(*n), std::string("'") + key + "' " + t.where() +
                             " is not allowed for source = \"fullscreen\" (the renderer supplies the full-screen "
                             "vertex shader)");
  }
  // Triangle passes only: smooth silhouettes, and drawing into the G-buffer.
  for (const char* key : {"silhouettes", "target"})
    if (const toml::node* n = t.find(key); n && pass.source != Source::Triangles)
      fail(lineOf(*n), std::string("'") + key + "' " + t.where() + " is only allowed with source = \"triangles\" " +
                           "(this pass has source = \"" + source + "\")");
  if (auto b = t.boolean("program_textures")) {
    if (*b && pass.source != Source::Triangles && pass.source != Source::Points)
      fail(t.lineOfKey("program_textures"), "'program_textures' " + t.where() +
                                                " is only allowed with source = \"triangles\" or \"points\"");
    pass.program_textures = *b;
  }
  if (auto s = t.choice("silhouettes", {"none", "smooth"})) pass.smooth_silhouettes = *s == 1;
  if (auto s = t.choice("target", {"image", "gbuffer"})) pass.target_gbuffer = *s == 1;
  if (pass.smooth_silhouettes && pass.target_gbuffer)
    fail(t.lineOfKey("target"), "'target' " + t.where() +
                                    " cannot be \"gbuffer\" with silhouettes = \"smooth\" (the G-buffer holds "
                                    "surfaces, not lines)");
  if (pass.source != Source::Fullscreen && !pass.smooth_silhouettes) t.require("vertex");
  t.require("fragment");
  if (pass.smooth_silhouettes) {
    // The renderer's own stages find the zero crossings of n.v; a style
    // may replace them (a vertex shader that bends normals, say).
    pass.vertex = search.resolveOr(t, "vertex", "smooth_silhouette.vert", pass.line);
    pass.geometry = search.resolveOr(t, "geometry", "smooth_silhouette.geom", pass.line);
  } else {
    pass.vertex = search.resolve(t, "vertex");
    pass.geometry = search.resolve(t, "geometry");
  }
  pass.fragment = search.resolve(t, "fragment");

  if (pass.source == Source::Edges) {
    t.require("edges");
    readEdges(t, pass);
    if (auto c = t.choice("classify", {"cpu", "gpu"})) pass.classify_gpu = *c == 1;
  } else {
    for (const char* key : {"edges", "classify"})
      if (const toml::node* n = t.find(key))
        fail(lineOf(*n), std::string("'") + key + "' " + t.where() + " is only allowed with source = \"edges\" " +
                             "(this pass has source = \"" + source + "\")");
  }

  pass.depth_test = t.boolean("depth_test").value_or(true);
  pass.depth_write = t.boolean("depth_write").value_or(true);
  if (auto bias = t.number("depth_bias")) {
    if (std::fabs(*bias) > 1e6)
      fail(t.lineOfKey("depth_bias"), "'depth_bias' " + t.where() + " is " + num(*bias) + ", outside [-1e6, 1e6]");
    pass.depth_bias = static_cast<float>(*bias);
  }
  pass.depth_slope = readDepthSlope(t, params);
  if (pass.depth_slope.set && pass.source != Source::Triangles)
    fail(t.lineOfKey("depth_slope"), "'depth_slope' " + t.where() + " is only allowed with source = \"triangles\" " +
                                         "(this pass has source = \"" + source + "\")");
  if (auto b = t.choice("blend", {"none", "alpha", "add", "multiply"})) pass.blend = static_cast<Blend>(*b);
  if (auto c = t.choice("cull", {"none", "back", "front"})) pass.cull = static_cast<Cull>(*c);
  if (auto r = t.integer("repeat", 1, 16)) pass.repeat = static_cast<uint32_t>(*r);
  // The G-buffer holds one surface per pixel: blending would mix two
  // surfaces' normals and depths into neither.
  if (pass.target_gbuffer && pass.blend != Blend::None)
    fail(t.lineOfKey("blend"), "'blend' " + t.where() + " must be \"none\" with target = \"gbuffer\"");
  return pass;
}

// ---------------------------------------------------------------------------
// The file.

uint32_t readNeeds(const Table& t) {
  const toml::node* n = t.find("needs");
  if (!n) return 0;
  const toml::array* a = n->as_array();
  if (!a) t.wrongType("needs", *n, "an array of strings");
  uint32_t needs = 0;
  for (const toml::node& e : *a) {
    if (!e.is_string()) t.wrongType("needs", e, "an array of strings");
    const std::string_view s = e.as_string()->get();
    if (s == "all") {
      needs |= scene::kNeedAll;
      continue;
    }
    uint32_t k = 0;
    while (k < scene::kNeedCount && s != scene::needName(k)) ++k;
    if (k == scene::kNeedCount) {
      std::string known = "all";
      for (uint32_t i = 0; i < scene::kNeedCount; ++i) known += std::string(", ") + scene::needName(i);
      fail(lineOf(e), "unknown need '" + std::string(s) + "' (known: " + known + ")");
    }
    needs |= 1u << k;
  }
  return needs;
}

void readStyle(const toml::table& root, const fs::path& file, const std::vector<std::string>& shader_dirs,
               Style& style) {
  const Table t(root, "at the top level", 0);
  t.allowOnly({"name", "description", "background", "needs", "params", "textures", "pass"});
  style.name = *t.string("name", true);
  if (!isStyleName(style.name))
    fail(t.lineOfKey("name"), "style name '" + style.name + "' must be lowercase letters, digits and '-'");
  style.description = *t.string("description", true);
  if (const toml::node* bg = t.find("background")) {
    // "program": the colour the program cleared its frame to (passthrough).
    if (bg->is_string() && bg->value<std::string>() == std::string("program"))
      style.background_program = true;
    else
      style.background = t.colorOf("background", *bg);
  }
  const uint32_t file_needs = readNeeds(t);

  std::map<std::string, int> shader_names;  // params and textures share the GLSL namespace
  if (const toml::node* n = t.find("params")) {
    for (auto&& [k, v] : tableOf(*n, "[params]")) {
      style.params.push_back(readParam(std::string(k.str()), v, lineOf(k)));
      shader_names[style.params.back().name] = lineOf(k);
    }
  }
  if (const toml::node* n = t.find("textures")) {
    for (auto&& [k, v] : tableOf(*n, "[textures]")) {
      const std::string name(k.str());
      if (auto it = shader_names.find(name); it != shader_names.end())
        fail(lineOf(k), "texture '" + name + "' has the name of the param at line " + std::to_string(it->second));
      style.textures.push_back(readTexture(name, v, lineOf(k)));
    }
  }
  std::sort(style.params.begin(), style.params.end(), [](auto& a, auto& b) { return a.name < b.name; });
  std::sort(style.textures.begin(), style.textures.end(), [](auto& a, auto& b) { return a.name < b.name; });

  const toml::node* passes = t.find("pass");
  if (!passes) fail(0, "no [[pass]]: a style draws at least one pass");
  const toml::array* a = passes->as_array();
  if (a && a->empty()) fail(lineOf(*passes), "'pass' is empty: a style draws at least one pass");
  if (!a || !a->is_array_of_tables())
    fail(lineOf(*passes), "'pass' must be an array of tables ([[pass]]), not " +
                              std::string(a ? "an array of values" : typeName(*passes)));
  const ShaderSearch search{file.parent_path(), shader_dirs};
  std::map<std::string, int> pass_names;
  for (size_t i = 0; i < a->size(); ++i) {
    Pass p = readPass(*a->get(i), i, search, style.params);
    if (auto it = pass_names.find(p.name); it != pass_names.end())
      fail(p.line, "duplicate pass name '" + p.name + "' (first at line " + std::to_string(it->second) + ")");
    pass_names[p.name] = p.line;
    style.passes.push_back(std::move(p));
  }
  style.needs = deriveNeeds(style, file_needs);
}

}  // namespace

bool loadStyle(const std::string& path, const std::vector<std::string>& shader_dirs, Style& style, LoadError& error) {
  std::error_code ec;
  const fs::path file = fs::absolute(path, ec).lexically_normal();
  error = LoadError{};
  error.file = file.string();

  std::ifstream in(file, std::ios::binary);
  if (!in || fs::is_directory(file, ec)) {
    error.message = fs::exists(file, ec) ? "cannot read the style file" : "no such style file";
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();

  try {
    const toml::table root = toml::parse(text.str(), file.string());
    Style loaded;
    loaded.file = file.string();
    readStyle(root, file, shader_dirs, loaded);
    style = std::move(loaded);
    return true;
  } catch (const toml::parse_error& e) {
    error.line = static_cast<int>(e.source().begin.line);
    error.message = "TOML syntax error: " + std::string(e.description());
  } catch (const Failure& f) {
    error.line = f.line;
    error.message = f.message;
  }
  return false;
}

uint32_t deriveNeeds(const Style& style, uint32_t extra_needs) {
  uint32_t needs = extra_needs;
  for (const Pass& p : style.passes) {
    switch (p.source) {
      case Source::Triangles:
      case Source::Lines:
      case Source::Points:
        needs |= scene::kNeedLocations | scene::kNeedVertexNormals | scene::kNeedFaceNormals;
        // n.v interpolated inside triangles needs normals that vary across
        // them: smooth ones where the program gave none.
        if (p.smooth_silhouettes) needs |= scene::kNeedSmoothNormals;
        break;
      case Source::Edges:
        needs |= scene::kNeedEdges | scene::kNeedFaceNormals;
        // Every edge drawn: the filter selects nothing, so no flag is needed
        // for it (a shader that reads the flags lists them in `needs`).
        if (p.all_edges) break;
        // With classify = "gpu" the geometry shader decides silhouettes from
        // the two face normals in the edge buffer.
        if ((p.edge_filter & RS_EDGE_SILHOUETTE) && !p.classify_gpu) needs |= scene::kNeedSilhouettes;
        if (p.edge_filter & RS_EDGE_CREASE) needs |= scene::kNeedCreases;
        break;
      case Source::Fullscreen:
        break;
    }
  }
  return scene::closeNeeds(needs);
}

std::string paramGlslExpression(const Param& p, uint32_t slot) {
  const std::string v = "rs_params[" + std::to_string(slot) + "]";
  switch (p.type) {
    case ParamType::Float:
      return v + ".x";
    case ParamType::Int:
      return "int(" + v + ".x)";
    case ParamType::Bool:
      return "(" + v + ".x != 0.0)";
    case ParamType::Vec2:
      return v + ".xy";
    case ParamType::Vec3:
      return v + ".xyz";
    case ParamType::Vec4:
    case ParamType::Color:
      return v;
  }
  return v;
}

}  // namespace restyle::styles
