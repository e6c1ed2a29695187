// The style loader: every kind of mistake reported as the exact
// "file:line: message", and successful loads checked field by field.
#include <gtest/gtest.h>

#include "scene/frame.h"
#include "shaders/frame_layout.h"
#include "style_testing.h"

namespace restyle::styles {
namespace {

using testing::StyleDir;

// The smallest valid style, to which each test adds its mistake.
const std::string kHead = "name = \"t\"\ndescription = \"A test.\"\n";
const std::string kPass = "[[pass]]\nname = \"fill\"\nvertex = \"a.vert\"\nfragment = \"a.frag\"\n";

class LoaderTest : public ::testing::Test {
 protected:
  // Writes the style as s.toml and loads it; the load must fail.
  LoadError fails(const std::string& text, const std::vector<std::string>& shader_dirs = {}) {
    file_ = dir_.write("s.toml", text);
    Style style;
    style.name = "untouched";
    LoadError e;
    EXPECT_FALSE(loadStyle(file_, shader_dirs, style, e)) << text;
    EXPECT_EQ(style.name, "untouched");
    EXPECT_EQ(e.file, file_);
    return e;
  }
  Style loads(const std::string& text, const std::vector<std::string>& shader_dirs = {}) {
    file_ = dir_.write("s.toml", text);
    Style style;
    LoadError e;
    EXPECT_TRUE(loadStyle(file_, shader_dirs, style, e)) << e.str();
    return style;
  }
  // "FILE:line: " for this test's style file.
  std::string at(int line) const { return file_ + ":" + std::to_string(line) + ": "; }

  StyleDir dir_;
  std::string file_;
};

TEST_F(LoaderTest, TomlSyntaxError) {
  const LoadError e = fails(kHead + "background = [1, 1,, 1]\n\n" + kPass);
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.str().rfind(at(3) + "TOML syntax error: ", 0), 0u) << e.str();
}

TEST_F(LoaderTest, TomlDuplicateKeyIsASyntaxError) {
  const LoadError e = fails(kHead + "name = \"again\"\n" + kPass);
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.str().rfind(at(3) + "TOML syntax error: ", 0), 0u) << e.str();
}

TEST_F(LoaderTest, UnknownTopLevelKey) {
  const LoadError e = fails(kHead + "colour = 1\n" + kPass);
  EXPECT_EQ(e.str(), at(3) +
                         "unknown key 'colour' at the top level (known keys: name, description, background, "
                         "needs, params, textures, pass)");
}

TEST_F(LoaderTest, UnknownPassKey) {
  const LoadError e = fails(kHead + kPass + "line_width = 2\n");
  EXPECT_EQ(e.str().rfind(at(7) + "unknown key 'line_width' in [[pass]] 'fill' (known keys: name, source, ", 0), 0u)
      << e.str();
}

TEST_F(LoaderTest, TheFirstUnknownKeyInTheFileIsReported) {
  // toml++ keeps keys sorted; the loader reports in file order.
  const LoadError e = fails(kHead + kPass + "zz = 1\naa = 2\n");
  EXPECT_EQ(e.line, 7);
  EXPECT_NE(e.message.find("'zz'"), std::string::npos);
}

TEST_F(LoaderTest, UnknownParamAndTextureKeys) {
  LoadError e = fails(kHead + "[params]\nw = { type = \"float\", default = 1.0, step = 0.1 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "unknown key 'step' in param 'w' (known keys: type, default, min, max, description)");
  e = fails(kHead + "[textures]\ntam = { kind = \"tam\", colors = [[0,0,0],[1,1,1]] }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "unknown key 'colors' in texture 'tam' (known keys: kind, tones, size, seed, filter)");
}

TEST_F(LoaderTest, WrongTypes) {
  LoadError e = fails(kHead + kPass + "repeat = \"2\"\n");
  EXPECT_EQ(e.str(), at(7) + "'repeat' in [[pass]] 'fill' must be an integer, not a string");
  e = fails(kHead + kPass + "depth_test = 1\n");
  EXPECT_EQ(e.str(), at(7) + "'depth_test' in [[pass]] 'fill' must be a boolean, not an integer");
  e = fails(kHead + "background = \"white\"\n" + kPass);
  EXPECT_EQ(e.str(),
            at(3) + "'background' at the top level must be an array of 3 or 4 numbers (RGB or RGBA), not a string");
  e = fails("name = 3\ndescription = \"d\"\n" + kPass);
  EXPECT_EQ(e.str(), at(1) + "'name' at the top level must be a string, not an integer");
  e = fails(kHead + "[params]\nn = { type = \"int\", default = 2.5 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'default' in param 'n' must be an integer, not a float");
  e = fails(kHead + "[params]\nv = { type = \"vec3\", default = [1, 2] }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'default' in param 'v' has 2 components, expected 3");
  e = fails(kHead + "[pass]\nname = \"fill\"\n");
  EXPECT_EQ(e.str(), at(3) + "'pass' must be an array of tables ([[pass]]), not a table");
  e = fails(kHead + "pass = [1, 2]\n");
  EXPECT_EQ(e.str(), at(3) + "'pass' must be an array of tables ([[pass]]), not an array of values");
  e = fails(kHead + "pass = []\n");
  EXPECT_EQ(e.str(), at(3) + "'pass' is empty: a style draws at least one pass");
  e = fails(kHead + "[params]\nw = 1.0\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "param 'w' must be a table, not a float");
  e = fails(kHead + kPass + "edges = 3\nsource = \"edges\"\n");
  EXPECT_EQ(e.str(), at(7) + "'edges' in [[pass]] 'fill' must be an array of edge kinds or \"all\", not an integer");
  e = fails(kHead + "needs = \"screen\"\n" + kPass);
  EXPECT_EQ(e.str(), at(3) + "'needs' at the top level must be an array of strings, not a string");
  e = fails(kHead + "[textures]\nt = { kind = \"tam\", seed = -1 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'seed' in texture 't' is -1, outside 0..4294967295");
  e = fails(kHead + "params = 3\n" + kPass);
  EXPECT_EQ(e.str(), at(3) + "[params] must be a table, not an integer");
}

TEST_F(LoaderTest, ParamDefaultOutOfRange) {
  const LoadError e =
      fails(kHead + "[params]\nwidth = { type = \"float\", default = 30.0, min = 0.5, max = 20.0 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "default 30 of param 'width' is above its max 20");
  const LoadError below = fails(kHead + "[params]\nk = { type = \"int\", default = 1, min = 2, max = 8 }\n" + kPass);
  EXPECT_EQ(below.str(), at(4) + "default 1 of param 'k' is below its min 2");
  const LoadError vec =
      fails(kHead + "[params]\n\nv = { type = \"vec2\", default = [0.5, 2.0], min = 0, max = [1, 1] }\n" + kPass);
  EXPECT_EQ(vec.str(), at(5) + "default 2 of param 'v' is above its max 1 (component 1)");
  const LoadError inverted =
      fails(kHead + "[params]\nw = { type = \"float\", default = 1.0, min = 2.0, max = 0.5 }\n" + kPass);
  EXPECT_EQ(inverted.str(), at(4) + "min 2 of param 'w' is above its max 0.5");
}

TEST_F(LoaderTest, ValuesOutOfRange) {
  LoadError e = fails(kHead + kPass + "repeat = 0\n");
  EXPECT_EQ(e.str(), at(7) + "'repeat' in [[pass]] 'fill' is 0, outside 1..16");
  e = fails(kHead + kPass + "repeat = 17\n");
  EXPECT_EQ(e.str(), at(7) + "'repeat' in [[pass]] 'fill' is 17, outside 1..16");
  e = fails(kHead + "background = [1, 1, 1.5, 1]\n" + kPass);
  EXPECT_EQ(e.str(), at(3) + "'background' at the top level: colour component 1.5 is outside [0, 1]");
  e = fails(kHead + "background = [1, 1]\n" + kPass);
  EXPECT_EQ(e.str(), at(3) + "'background' at the top level has 2 components; a colour has 3 (RGB) or 4 (RGBA)");
  e = fails(kHead + "[textures]\np = { kind = \"paper\", size = 100 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'size' in texture 'p' is 100, not a power of two (16, 32, ... 4096)");
  e = fails(kHead + "[textures]\np = { kind = \"paper\", size = 8192 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'size' in texture 'p' is 8192, outside 16..4096");
  e = fails(kHead + "[textures]\nt = { kind = \"tam\", size = 2048 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'size' in texture 't' is 2048, outside 16..1024");
  e = fails(kHead + "[textures]\nt = { kind = \"tam\", tones = 1 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'tones' in texture 't' is 1, outside 2..8");
  e = fails(kHead + "[textures]\np = { kind = \"paper\", strength = 1.5 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'strength' in texture 'p' is 1.5, outside [0, 1]");
  e = fails(kHead + "[textures]\nr = { kind = \"ramp\", colors = [[1, 1, 1, 1]] }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'colors' in texture 'r' has 1 colour(s); a ramp needs at least 2");
  e = fails(kHead + "[textures]\nr = { kind = \"ramp\", colors = [[0, 0, 0], [1, 2, 1]] }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'colors' in texture 'r': colour component 2 is outside [0, 1]");
  e = fails(kHead + "[params]\nc = { type = \"color\", default = [0, 0, -0.1, 1] }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'default' in param 'c': colour component -0.1 is outside [0, 1]");
  e = fails(kHead + kPass + "depth_bias = nan\n");
  EXPECT_EQ(e.str(), at(7) + "'depth_bias' in [[pass]] 'fill' must be finite");
}

TEST_F(LoaderTest, DepthSlopeIsANumberOrASumOfFloatParams) {
  const std::string params =
      "[params]\nline_width = { type = \"float\", default = 2.0, min = 0.5, max = 12.0 }\n"
      "k = { type = \"float\", default = 1.0, min = 0.0, max = 4.0 }\n";
  Style s = loads(kHead + params + kPass + "depth_slope = \"0.5 * line_width + 1 - k * 2\"\n");
  ASSERT_EQ(s.passes.size(), 1u);
  const DepthSlope& d = s.passes[0].depth_slope;
  EXPECT_TRUE(d.set);
  EXPECT_FLOAT_EQ(d.constant, 1.0f);
  ASSERT_EQ(d.terms.size(), 2u);
  // Params sorted by name: k is slot 0, line_width slot 1.
  EXPECT_EQ(d.terms[0].param, 1u);
  EXPECT_FLOAT_EQ(d.terms[0].coef, 0.5f);
  EXPECT_EQ(d.terms[1].param, 0u);
  EXPECT_FLOAT_EQ(d.terms[1].coef, -2.0f);
  EXPECT_FLOAT_EQ(d.pixels({{3, 0, 0, 0}, {6, 0, 0, 0}}), 0.5f * 6 + 1 - 2 * 3);
  s = loads(kHead + kPass + "depth_slope = 2.5\n");
  EXPECT_TRUE(s.passes[0].depth_slope.set);
  EXPECT_FLOAT_EQ(s.passes[0].depth_slope.pixels({}), 2.5f);
  EXPECT_FALSE(loads(kHead + kPass).passes[0].depth_slope.set);
}

TEST_F(LoaderTest, DepthSlopeMistakes) {
  const std::string params =
      "[params]\nw = { type = \"float\", default = 2.0, min = 0.5, max = 12.0 }\n"
      "open = { type = \"float\", default = 2.0 }\nb = { type = \"bool\", default = true }\n";
  const std::string where = "'depth_slope' in [[pass]] 'fill'";
  // The value written, and the message after "FILE:11: 'depth_slope' in [[pass]] 'fill'".
  const std::pair<const char*, const char*> mistakes[] = {
      {"\"0.5 * width\"", " names 'width', which is not a param of this style"},
      {"\"b\"", " names 'b', which is not a float param"},
      {"\"open + 1\"", " names 'open', which has no max: the offset must stay within [-1000, 1000] pixels"},
      {"\"w * w\"", ": a term may name one param only (\"w * w\")"},
      {"\"w 2\"", ": expected '+' or '-' at '2' in \"w 2\""},
      {"\"1 + * w\"", ": expected a number or a float param at '* w' in \"1 + * w\""},
      {"\"  \"", " is empty"},
      {"\"100 * w\"", " can reach 1200 pixels; it must stay within [-1000, 1000]"},
      {"[1]", " must be a number or a string (\"0.5 * line_width + 1\"), not an array"},
  };
  for (const auto& [value, message] : mistakes) {
    const LoadError e = fails(kHead + params + kPass + "depth_slope = " + value + "\n");
    EXPECT_EQ(e.str(), at(11) + where + message);
  }
  const LoadError e = fails(kHead + "[[pass]]\nname = \"fill\"\nsource = \"edges\"\nedges = [\"silhouette\"]\n"
                            "vertex = \"a.vert\"\nfragment = \"a.frag\"\ndepth_slope = 1\n");
  EXPECT_EQ(e.str(), at(9) + where + " is only allowed with source = \"triangles\" (this pass has source = \"edges\")");
}

TEST_F(LoaderTest, UnknownWords) {
  LoadError e = fails(kHead + kPass + "blend = \"screen\"\n");
  EXPECT_EQ(e.str(), at(7) + "'blend' in [[pass]] 'fill' is \"screen\"; expected one of none, alpha, add, multiply");
  e = fails(kHead + kPass + "source = \"quads\"\n");
  EXPECT_EQ(e.str(), at(7) +
                         "'source' in [[pass]] 'fill' is \"quads\"; expected one of triangles, edges, lines, "
                         "points, fullscreen");
  e = fails(kHead + "needs = [\"screen\", \"magic\"]\n" + kPass);
  EXPECT_EQ(e.str().rfind(at(3) + "unknown need 'magic' (known: all, locations, edges, ", 0), 0u) << e.str();
  e = fails(kHead + "[params]\nw = { type = \"double\", default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(),
            at(4) + "'type' in param 'w' is \"double\"; expected one of float, int, bool, vec2, vec3, vec4, color");
  e = fails(kHead + "[textures]\nn = { kind = \"noise\" }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "'kind' in texture 'n' is \"noise\"; expected one of ramp, tam, paper");
  e = fails(kHead + kPass +
            "[[pass]]\nname = \"ink\"\nsource = \"edges\"\nvertex = \"edge.vert\"\nfragment = \"edge.frag\"\n"
            "edges = [\"silhouette\", \"outline\"]\n");
  EXPECT_EQ(e.str(), at(12) +
                         "unknown edge kind 'outline' in [[pass]] 'ink' (known: silhouette, crease, boundary, "
                         "nonmanifold, drawn, all)");
  e = fails("name = \"Toon Style\"\ndescription = \"d\"\n" + kPass);
  EXPECT_EQ(e.str(), at(1) + "style name 'Toon Style' must be lowercase letters, digits and '-'");
}

TEST_F(LoaderTest, MissingShader) {
  const std::string extra = (dir_.path() / "shaders").string();
  const LoadError e =
      fails(kHead + "[[pass]]\nname = \"fill\"\nvertex = \"a.vert\"\n\nfragment = \"missing.frag\"\n", {extra});
  EXPECT_EQ(e.str(), at(7) + "cannot find shader 'missing.frag' (looked in " + dir_.str() + ", " + extra + ")");
  const LoadError abs =
      fails(kHead + "[[pass]]\nname = \"fill\"\nvertex = \"/nowhere/x.vert\"\nfragment = \"a.frag\"\n");
  EXPECT_EQ(abs.str(), at(5) + "cannot find shader '/nowhere/x.vert' (looked in /nowhere)");
  const LoadError geom = fails(kHead + kPass + "geometry = \"nope.geom\"\n");
  EXPECT_EQ(geom.str(), at(7) + "cannot find shader 'nope.geom' (looked in " + dir_.str() + ")");
}

TEST_F(LoaderTest, MissingRequiredKeys) {
  LoadError e = fails("description = \"d\"\n" + kPass);
  EXPECT_EQ(e.str(), file_ + ": missing required key 'name' at the top level");
  EXPECT_EQ(e.line, 0);
  e = fails("name = \"t\"\n" + kPass);
  EXPECT_EQ(e.str(), file_ + ": missing required key 'description' at the top level");
  e = fails(kHead + "\n[[pass]]\nname = \"fill\"\nvertex = \"a.vert\"\n");
  EXPECT_EQ(e.str(), at(4) + "missing required key 'fragment' in [[pass]] 'fill'");
  e = fails(kHead + "[[pass]]\nname = \"fill\"\nfragment = \"a.frag\"\n");
  EXPECT_EQ(e.str(), at(3) + "missing required key 'vertex' in [[pass]] 'fill'");
  e = fails(kHead + kPass + "[[pass]]\nvertex = \"a.vert\"\nfragment = \"a.frag\"\n");
  EXPECT_EQ(e.str(), at(7) + "missing required key 'name' in [[pass]] #2");
  e = fails(kHead + "[[pass]]\nname = \"ink\"\nsource = \"edges\"\nvertex = \"edge.vert\"\nfragment = \"edge.frag\"\n");
  EXPECT_EQ(e.str(), at(3) + "missing required key 'edges' in [[pass]] 'ink'");
  e = fails(kHead + "[params]\nw = { type = \"float\" }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "missing required key 'default' in param 'w'");
  e = fails(kHead + "[params]\nw = { default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "missing required key 'type' in param 'w'");
  e = fails(kHead + "[textures]\n\nr = { colors = [[0, 0, 0], [1, 1, 1]] }\n" + kPass);
  EXPECT_EQ(e.str(), at(5) + "missing required key 'kind' in texture 'r'");
  e = fails(kHead + "[textures]\nr = { kind = \"ramp\" }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "missing required key 'colors' in texture 'r'");
  e = fails(kHead);
  EXPECT_EQ(e.str(), file_ + ": no [[pass]]: a style draws at least one pass");
}

TEST_F(LoaderTest, EdgesKeysOnlyOnEdgesPasses) {
  LoadError e = fails(kHead + kPass + "edges = [\"silhouette\"]\n");
  EXPECT_EQ(e.str(), at(7) +
                         "'edges' in [[pass]] 'fill' is only allowed with source = \"edges\" (this pass has "
                         "source = \"triangles\")");
  e = fails(kHead + kPass + "source = \"points\"\nclassify = \"gpu\"\n");
  EXPECT_EQ(e.str(), at(8) +
                         "'classify' in [[pass]] 'fill' is only allowed with source = \"edges\" (this pass has "
                         "source = \"points\")");
  e = fails(kHead +
            "[[pass]]\nname = \"ink\"\nsource = \"edges\"\nvertex = \"edge.vert\"\nfragment = \"edge.frag\"\n"
            "edges = []\n");
  EXPECT_EQ(e.str(), at(8) + "'edges' in [[pass]] 'ink' is empty; name the edges to draw (or \"all\")");
}

TEST_F(LoaderTest, FullscreenPassesTakeNoVertexShader) {
  LoadError e = fails(kHead +
                      "[[pass]]\nname = \"post\"\nsource = \"fullscreen\"\nvertex = \"a.vert\"\n"
                      "fragment = \"post.frag\"\n");
  EXPECT_EQ(e.str(), at(6) +
                         "'vertex' in [[pass]] 'post' is not allowed for source = \"fullscreen\" (the renderer "
                         "supplies the full-screen vertex shader)");
  const Style s = loads(kHead + "[[pass]]\nname = \"post\"\nsource = \"fullscreen\"\nfragment = \"post.frag\"\n");
  ASSERT_EQ(s.passes.size(), 1u);
  EXPECT_EQ(s.passes[0].source, Source::Fullscreen);
  EXPECT_EQ(s.passes[0].vertex, "");
  EXPECT_EQ(s.passes[0].fragment, (dir_.path() / "post.frag").string());
  EXPECT_EQ(s.needs, scene::kNeedLocations);  // closeNeeds always adds locations
}

TEST_F(LoaderTest, BadParamAndTextureNames) {
  LoadError e = fails(kHead + "[params]\n\"2x\" = { type = \"float\", default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(),
            at(4) + "param name '2x' is not a GLSL identifier (letters, digits and '_', not starting with a digit)");
  e = fails(kHead + "[params]\nrs_width = { type = \"float\", default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(),
            at(4) + "param name 'rs_width' is reserved (names starting with 'rs' or 'gl_' belong to the renderer)");
  e = fails(kHead + "[params]\ngl_x = { type = \"float\", default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(),
            at(4) + "param name 'gl_x' is reserved (names starting with 'rs' or 'gl_' belong to the renderer)");
  e = fails(kHead + "[params]\nfloat = { type = \"float\", default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "param name 'float' is a GLSL keyword");
  e = fails(kHead + "[params]\nstep = { type = \"float\", default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "param name 'step' is the name of a GLSL built-in function");
  e = fails(kHead + "[params]\na__b = { type = \"float\", default = 1.0 }\n" + kPass);
  EXPECT_EQ(e.str(), at(4) + "param name 'a__b' is reserved (GLSL reserves names containing '__')");
  e = fails(kHead + "[textures]\nrsPaper = { kind = \"paper\" }\n" + kPass);
  EXPECT_EQ(e.str(),
            at(4) + "texture name 'rsPaper' is reserved (names starting with 'rs' or 'gl_' belong to the renderer)");
  e = fails(kHead +
            "[params]\nink = { type = \"color\", default = [0, 0, 0, 1] }\n[textures]\n"
            "ink = { kind = \"paper\" }\n" +
            kPass);
  EXPECT_EQ(e.str(), at(6) + "texture 'ink' has the name of the param at line 4");
}

TEST_F(LoaderTest, DuplicatePassNames) {
  const LoadError e = fails(kHead + kPass + "\n" + kPass);
  EXPECT_EQ(e.str(), at(8) + "duplicate pass name 'fill' (first at line 3)");
}

TEST_F(LoaderTest, NoSuchFile) {
  Style s;
  LoadError e;
  EXPECT_FALSE(loadStyle(dir_.str() + "/sub/../none.toml", {}, s, e));
  EXPECT_EQ(e.str(), dir_.str() + "/none.toml: no such style file");
}

TEST_F(LoaderTest, RelativePathsAreMadeAbsolute) {
  dir_.write("s.toml", kHead + kPass);
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir_.path());
  Style s;
  LoadError e;
  const bool ok = loadStyle("./s.toml", {}, s, e);
  std::filesystem::current_path(cwd);
  ASSERT_TRUE(ok) << e.str();
  EXPECT_EQ(s.file, (dir_.path() / "s.toml").string());
  EXPECT_EQ(s.passes[0].vertex, (dir_.path() / "a.vert").string());
}

TEST_F(LoaderTest, ShadersBesideTheFileComeBeforeTheShaderDirs) {
  dir_.write("lib/a.frag", "void main() {}\n");
  dir_.write("lib/only.frag", "void main() {}\n");
  const std::string lib = dir_.str() + "/lib/";
  Style s = loads(kHead + kPass, {lib});
  EXPECT_EQ(s.passes[0].fragment, (dir_.path() / "a.frag").string());
  s = loads(kHead + "[[pass]]\nname = \"fill\"\nvertex = \"a.vert\"\nfragment = \"only.frag\"\n", {lib});
  EXPECT_EQ(s.passes[0].fragment, (dir_.path() / "lib" / "only.frag").string());
  s = loads(kHead + "[[pass]]\nname = \"fill\"\nvertex = \"./lib/../a.vert\"\nfragment = \"a.frag\"\n");
  EXPECT_EQ(s.passes[0].vertex, (dir_.path() / "a.vert").string());
}

TEST_F(LoaderTest, EveryFieldOfAFullStyle) {
  const Style s = loads(R"(name = "full-test"
description = "Every key."
background = [0.1, 0.2, 0.3]
needs = ["screen", "objects"]

[params]
width = { type = "float", default = 2.0, min = 0.5, max = 20.0, description = "Line width." }
ink = { type = "color", default = [0.0, 0.1, 0.2, 0.5] }
bands = { type = "int", default = 3, min = 2, max = 8 }
on = { type = "bool", default = true }
offset = { type = "vec2", default = [0.5, -0.5], min = -1, max = [1, 2] }
light = { type = "vec3", default = [0, 1, 0] }
tint = { type = "vec4", default = [1, 2, 3, 4] }

[textures]
ramp = { kind = "ramp", colors = [[0.2, 0.2, 0.2, 1], [1, 1, 1]], size = 64 }
tam = { kind = "tam", tones = 4, size = 128, seed = 7 }
paper = { kind = "paper", size = 512, seed = 3, strength = 0.25, filter = "nearest" }

[[pass]]
name = "fill"
source = "triangles"
vertex = "a.vert"
fragment = "a.frag"
cull = "back"
depth_bias = 0.5

[[pass]]
name = "ink"
source = "edges"
vertex = "edge.vert"
geometry = "edge.geom"
fragment = "edge.frag"
edges = ["silhouette", "boundary", "drawn"]
classify = "gpu"
depth_write = false
blend = "alpha"
repeat = 3

[[pass]]
name = "grain"
source = "fullscreen"
fragment = "post.frag"
depth_test = false
blend = "multiply"
)");
  EXPECT_EQ(s.name, "full-test");
  EXPECT_EQ(s.description, "Every key.");
  EXPECT_EQ(s.file, file_);
  EXPECT_EQ(s.background, (std::array<float, 4>{0.1f, 0.2f, 0.3f, 1.0f}));

  ASSERT_EQ(s.params.size(), 7u);
  const char* names[] = {"bands", "ink", "light", "offset", "on", "tint", "width"};  // sorted
  for (size_t i = 0; i < 7; ++i) EXPECT_EQ(s.params[i].name, names[i]);
  const Param& bands = s.params[0];
  EXPECT_EQ(bands.type, ParamType::Int);
  EXPECT_EQ(bands.value[0], 3.0f);
  EXPECT_TRUE(bands.has_min && bands.has_max);
  EXPECT_EQ(bands.min[0], 2.0f);
  EXPECT_EQ(bands.max[0], 8.0f);
  EXPECT_EQ(bands.line, 9);
  const Param& ink = s.params[1];
  EXPECT_EQ(ink.type, ParamType::Color);
  EXPECT_EQ(ink.value, (std::array<float, 4>{0.0f, 0.1f, 0.2f, 0.5f}));
  EXPECT_TRUE(ink.has_min && ink.has_max);
  EXPECT_EQ(ink.max, (std::array<float, 4>{1, 1, 1, 1}));
  EXPECT_EQ(s.params[2].type, ParamType::Vec3);
  EXPECT_FALSE(s.params[2].has_min || s.params[2].has_max);
  const Param& offset = s.params[3];
  EXPECT_EQ(offset.type, ParamType::Vec2);
  EXPECT_EQ(offset.value[0], 0.5f);
  EXPECT_EQ(offset.value[1], -0.5f);
  EXPECT_EQ(offset.min[0], -1.0f);
  EXPECT_EQ(offset.min[1], -1.0f);
  EXPECT_EQ(offset.max[1], 2.0f);
  EXPECT_EQ(s.params[4].type, ParamType::Bool);
  EXPECT_EQ(s.params[4].value[0], 1.0f);
  EXPECT_EQ(s.params[5].type, ParamType::Vec4);
  EXPECT_EQ(s.params[5].value, (std::array<float, 4>{1, 2, 3, 4}));
  const Param& width = s.params[6];
  EXPECT_EQ(width.type, ParamType::Float);
  EXPECT_EQ(width.value[0], 2.0f);
  EXPECT_EQ(width.min[0], 0.5f);
  EXPECT_EQ(width.max[0], 20.0f);
  EXPECT_EQ(width.description, "Line width.");
  EXPECT_EQ(width.line, 7);

  ASSERT_EQ(s.textures.size(), 3u);
  const TextureSpec& paper = s.textures[0];
  EXPECT_EQ(paper.name, "paper");
  EXPECT_EQ(paper.kind, TextureKind::Paper);
  EXPECT_EQ(paper.size, 512u);
  EXPECT_EQ(paper.seed, 3u);
  EXPECT_EQ(paper.strength, 0.25f);
  EXPECT_TRUE(paper.nearest);
  const TextureSpec& ramp = s.textures[1];
  EXPECT_EQ(ramp.kind, TextureKind::Ramp);
  ASSERT_EQ(ramp.colors.size(), 2u);
  EXPECT_EQ(ramp.colors[0], (std::array<float, 4>{0.2f, 0.2f, 0.2f, 1.0f}));
  EXPECT_EQ(ramp.colors[1], (std::array<float, 4>{1, 1, 1, 1}));
  EXPECT_EQ(ramp.size, 64u);
  EXPECT_TRUE(ramp.nearest);  // the ramp default
  EXPECT_EQ(ramp.line, 16);
  const TextureSpec& tam = s.textures[2];
  EXPECT_EQ(tam.kind, TextureKind::ToneArtMap);
  EXPECT_EQ(tam.tones, 4u);
  EXPECT_EQ(tam.size, 128u);
  EXPECT_EQ(tam.seed, 7u);
  EXPECT_FALSE(tam.nearest);

  ASSERT_EQ(s.passes.size(), 3u);
  const Pass& fill = s.passes[0];
  EXPECT_EQ(fill.name, "fill");
  EXPECT_EQ(fill.source, Source::Triangles);
  EXPECT_EQ(fill.vertex, dir_.str() + "/a.vert");
  EXPECT_EQ(fill.geometry, "");
  EXPECT_EQ(fill.fragment, dir_.str() + "/a.frag");
  EXPECT_EQ(fill.cull, Cull::Back);
  EXPECT_EQ(fill.depth_bias, 0.5f);
  EXPECT_TRUE(fill.depth_test && fill.depth_write);
  EXPECT_EQ(fill.blend, Blend::None);
  EXPECT_EQ(fill.repeat, 1u);
  EXPECT_EQ(fill.line, 20);
  const Pass& ink_pass = s.passes[1];
  EXPECT_EQ(ink_pass.source, Source::Edges);
  EXPECT_EQ(ink_pass.geometry, dir_.str() + "/edge.geom");
  EXPECT_EQ(ink_pass.edge_filter, RS_EDGE_SILHOUETTE | RS_EDGE_BOUNDARY | RS_EDGE_DRAWN);
  EXPECT_FALSE(ink_pass.all_edges);
  EXPECT_TRUE(ink_pass.classify_gpu);
  EXPECT_TRUE(ink_pass.depth_test);
  EXPECT_FALSE(ink_pass.depth_write);
  EXPECT_EQ(ink_pass.blend, Blend::Alpha);
  EXPECT_EQ(ink_pass.cull, Cull::None);
  EXPECT_EQ(ink_pass.repeat, 3u);
  EXPECT_EQ(ink_pass.line, 28);
  const Pass& grain = s.passes[2];
  EXPECT_EQ(grain.source, Source::Fullscreen);
  EXPECT_FALSE(grain.depth_test);
  EXPECT_EQ(grain.blend, Blend::Multiply);

  using namespace scene;
  EXPECT_EQ(s.needs, kNeedLocations | kNeedVertexNormals | kNeedFaceNormals | kNeedEdges | kNeedScreen | kNeedObjects);
}

TEST_F(LoaderTest, ParamsAndTexturesAsTables) {
  const Style s = loads(kHead +
                        "\n[params.width]\ntype = \"float\"\ndefault = 2.0\n\n[textures.ramp]\nkind = \"ramp\"\n"
                        "colors = [[0, 0, 0], [1, 1, 1]]\nfilter = \"linear\"\n\n" +
                        kPass);
  ASSERT_EQ(s.params.size(), 1u);
  EXPECT_EQ(s.params[0].name, "width");
  EXPECT_EQ(s.params[0].line, 4);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].line, 8);
  EXPECT_FALSE(s.textures[0].nearest);
  const LoadError e = fails(kHead + "[params.width]\ntype = \"float\"\ndefault = 2.0\nmax = 1.0\n" + kPass);
  EXPECT_EQ(e.str(), at(5) + "default 2 of param 'width' is above its max 1");
}

TEST_F(LoaderTest, AllEdges) {
  const Style s = loads(kHead +
                        "[[pass]]\nname = \"wire\"\nsource = \"edges\"\nvertex = \"edge.vert\"\n"
                        "fragment = \"edge.frag\"\nedges = \"all\"\n");
  EXPECT_TRUE(s.passes[0].all_edges);
  EXPECT_EQ(s.passes[0].edge_filter,
            RS_EDGE_SILHOUETTE | RS_EDGE_CREASE | RS_EDGE_BOUNDARY | RS_EDGE_NONMANIFOLD | RS_EDGE_DRAWN);
  EXPECT_FALSE(s.passes[0].classify_gpu);
}

TEST(LoadErrorTest, Str) {
  EXPECT_EQ((LoadError{"/a/b.toml", 12, "bad"}).str(), "/a/b.toml:12: bad");
  EXPECT_EQ((LoadError{"/a/b.toml", 0, "bad"}).str(), "/a/b.toml: bad");
}

TEST(ParamGlslTest, Expressions) {
  Param p;
  const std::pair<ParamType, const char*> cases[] = {{ParamType::Float, "rs_params[3].x"},
                                                     {ParamType::Int, "int(rs_params[3].x)"},
                                                     {ParamType::Bool, "(rs_params[3].x != 0.0)"},
                                                     {ParamType::Vec2, "rs_params[3].xy"},
                                                     {ParamType::Vec3, "rs_params[3].xyz"},
                                                     {ParamType::Vec4, "rs_params[3]"},
                                                     {ParamType::Color, "rs_params[3]"}};
  for (auto [type, expected] : cases) {
    p.type = type;
    EXPECT_EQ(paramGlslExpression(p, 3), expected);
  }
}

}  // namespace
}  // namespace restyle::styles
