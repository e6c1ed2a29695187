// The program's textures, end to end (intercept/textures.h, vk/program_textures.h):
// app_textured (tests/apps/app_textured.c: an RGB checker uploaded with
// unpack alignment 1 and a row length, a luminance ramp, an RGBA texture
// with alpha holes under an alpha test, a sub-image between its frames)
// captured with --with-image:
//   - the frames hold the three textures with their sizes, base formats,
//     filters and wraps, and texels as the texture environment sees them;
//   - frame 1's checker has a new version with the one changed texel, the
//     other two keep theirs;
//   - the program's image and glGetError results are its own;
//   - passthrough draws both frames as the program did (render --compare).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <stdlib.h>

#include <array>
#include <string>
#include <vector>

#include "scene/rsf.h"
#include "tests/e2e/process.h"

namespace restyle::e2e {
namespace {

constexpr double kTimeout = 60.0;

struct Temp {
  std::string dir;
  Temp() {
    char tmpl[] = "/tmp/restyle-textures-XXXXXX";
    dir = mkdtemp(tmpl) ? tmpl : "/tmp";
  }
  ~Temp() { run({"rm", "-rf", dir}); }
  std::string file(const std::string& name) const { return dir + "/" + name; }
};

const scene::ProgramTexture* byName(const scene::Stream& s, uint32_t name) {
  for (const auto& t : s.textures)
    if (t.name == name) return &t;
  return nullptr;
}

std::array<uint8_t, 4> texel(const scene::ProgramTexture& t, uint32_t s, uint32_t r) {
  const uint8_t* p = t.rgba->data() + (size_t(r) * t.width + s) * 4;
  return {p[0], p[1], p[2], p[3]};
}

class TexturesE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    temp_ = new Temp;
    const std::string ppm = temp_->file("native.ppm");
    native_ = run({binPath("app_textured"), ppm}, testEnvironment(), kTimeout);
    readFile(ppm, native_ppm_);
    rsf_ = temp_->file("textured.rsf");
    capture_ = run({cliPath(), "capture", "--with-image", "-o", rsf_, "--", binPath("app_textured"),
                    temp_->file("captured.ppm")},
                   testEnvironment(), kTimeout);
    readFile(temp_->file("captured.ppm"), captured_ppm_);
    loaded_ = scene::loadCapture(rsf_, frames_, error_);
  }
  static void TearDownTestSuite() {
    delete temp_;
    temp_ = nullptr;
  }
  static Temp* temp_;
  static ProcResult native_, capture_;
  static std::string native_ppm_, captured_ppm_, rsf_, error_;
  static std::vector<scene::Stream> frames_;
  static bool loaded_;
};
Temp* TexturesE2E::temp_ = nullptr;
ProcResult TexturesE2E::native_, TexturesE2E::capture_;
std::string TexturesE2E::native_ppm_, TexturesE2E::captured_ppm_, TexturesE2E::rsf_, TexturesE2E::error_;
std::vector<scene::Stream> TexturesE2E::frames_;
bool TexturesE2E::loaded_ = false;

TEST_F(TexturesE2E, TheProgramIsUnchanged) {
  ASSERT_TRUE(native_.ok()) << native_.describe() << "\n" << native_.err;
  ASSERT_TRUE(capture_.ok()) << capture_.describe() << "\n" << capture_.err;
  EXPECT_FALSE(native_ppm_.empty());
  EXPECT_TRUE(captured_ppm_ == native_ppm_) << "the program's image differs under capture";
  EXPECT_NE(capture_.out.find(native_.out), std::string::npos)
      << "glGetError results differ:\nnative:\n" << native_.out << "captured:\n" << capture_.out;
  EXPECT_EQ(capture_.err.find("untextured"), std::string::npos) << capture_.err;
  EXPECT_EQ(capture_.err.find("not mirrored"), std::string::npos) << capture_.err;
}

TEST_F(TexturesE2E, FramesHoldTheTexturesAsSampled) {
  ASSERT_TRUE(loaded_) << error_;
  ASSERT_EQ(frames_.size(), 2u);
  for (const scene::Stream& s : frames_) {
    ASSERT_EQ(s.textures.size(), 3u);
    const scene::ProgramTexture* checker = byName(s, 1);
    const scene::ProgramTexture* ramp = byName(s, 2);
    const scene::ProgramTexture* spots = byName(s, 3);
    ASSERT_TRUE(checker && ramp && spots);
    EXPECT_EQ(checker->width, 5u);
    EXPECT_EQ(checker->height, 3u);
    EXPECT_EQ(checker->base_format, 0x1907u);  // GL_RGB
    EXPECT_EQ(checker->min_filter, 0x2600u);   // GL_NEAREST
    EXPECT_EQ(checker->wrap_s, 0x812Fu);       // GL_CLAMP_TO_EDGE
    EXPECT_EQ(ramp->base_format, 0x1909u);     // GL_LUMINANCE
    EXPECT_EQ(ramp->wrap_t, 0x2901u);          // GL_REPEAT
    EXPECT_EQ(spots->base_format, 0x1908u);    // GL_RGBA
    // The unpack row length and alignment were followed: row 1 starts at texel 7 of the source.
    EXPECT_EQ(texel(*checker, 0, 0), (std::array<uint8_t, 4>{40, 40, 230, 255}));
    EXPECT_EQ(texel(*checker, 1, 0), (std::array<uint8_t, 4>{230, 40, 40, 255}));
    EXPECT_EQ(texel(*checker, 0, 1), (std::array<uint8_t, 4>{230, 40, 40, 255}));
    EXPECT_EQ(texel(*checker, 4, 2), (std::array<uint8_t, 4>{40, 40, 230, 255}));
    // Luminance spread over R, G and B.
    EXPECT_EQ(texel(*ramp, 3, 2), (std::array<uint8_t, 4>{200, 200, 200, 255}));
    EXPECT_EQ(texel(*spots, 1, 0), (std::array<uint8_t, 4>{250, 250, 60, 0}));
    EXPECT_EQ(texel(*spots, 1, 1), (std::array<uint8_t, 4>{250, 250, 60, 255}));
  }
  const scene::ProgramTexture* before = byName(frames_[0], 1);
  const scene::ProgramTexture* after = byName(frames_[1], 1);
  EXPECT_NE(before->version, after->version) << "the sub-image gives the checker a new version";
  EXPECT_EQ(texel(*before, 2, 1), (std::array<uint8_t, 4>{230, 40, 40, 255}));
  EXPECT_EQ(texel(*after, 2, 1), (std::array<uint8_t, 4>{40, 230, 40, 255}));
  EXPECT_EQ(texel(*after, 3, 1), texel(*before, 3, 1));
  EXPECT_EQ(byName(frames_[0], 2)->version, byName(frames_[1], 2)->version);
  EXPECT_EQ(byName(frames_[0], 3)->version, byName(frames_[1], 3)->version);
}

TEST_F(TexturesE2E, PassthroughDrawsThemAsTheProgramDid) {
  ASSERT_TRUE(loaded_) << error_;
  for (const char* frame : {"0", "1"}) {
    const ProcResult r = run({cliPath(), "render", rsf_, "--frame", frame, "--compare", "--json", "--validate"},
                             testEnvironment(), kTimeout);
    ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    SCOPED_TRACE(r.out);
    // Texels sampled nearest, environments and the alpha test as GL's:
    // every pixel within 8/255, the mean under 1/255.
    EXPECT_LE(j.value("mean_abs_error", 255.0), 1.0);
    EXPECT_LE(j.value("share_over_8", 1.0), 0.0);
  }
}

}  // namespace
}  // namespace restyle::e2e
