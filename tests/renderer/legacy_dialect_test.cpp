// Files of version below 2: torrey's models when the scene bears one of torrey's marks, Mitsuba
// 0.5/0.6's otherwise, --dialect overriding; the choice said in a warning where it matters
// (plastic, phong) and part of the scene hash when it goes against the rule.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class LegacyDialectTest : public TempDirTest {
 protected:
  Scene scene_of(const std::string& body, LegacyDialect dialect = LegacyDialect::Auto,
                 const std::string& version = "0.6.0") {
    const std::string head = version.empty() ? "<scene>" : "<scene version=\"" + version + "\">";
    write_text(path("s.xml"), head + "\n" + body + "\n</scene>");
    return load_scene(path("s.xml"), {}, {}, dialect);
  }
  // The first BSDF built (each scene here defines the one under test first).
  static const BsdfModel& model(const Scene& scene) { return scene.bsdfs.at(0).model; }
  static std::string joined(const Scene& scene) {
    std::string all;
    for (const std::string& w : scene.warnings) all += w + "\n";
    return all;
  }
};

const char* kPlastic = R"(<bsdf type="plastic" id="p"><float name="intIOR" value="1.9"/>
  <rgb name="diffuseReflectance" value="0.3"/></bsdf>)";

TEST_F(LegacyDialectTest, PlasticIsMitsubasUnlessTheSceneBearsTorreysMark) {
  Scene mitsuba = scene_of(kPlastic);
  EXPECT_TRUE(std::holds_alternative<MitsubaPlasticBsdf>(model(mitsuba)));
  EXPECT_NE(joined(mitsuba).find("s.xml:2: plastic read as Mitsuba 0.6's (the scene has none of "
                                 "torrey's marks); --dialect torrey reads torrey's"),
            std::string::npos)
      << joined(mitsuba);
  // A versionless file follows the same rule.
  EXPECT_TRUE(std::holds_alternative<MitsubaPlasticBsdf>(model(scene_of(kPlastic, {}, ""))));
  // Each of torrey's marks makes it torrey's, wherever it is in the scene.
  for (const std::string& mark :
       {std::string("<background><rgb name=\"radiance\" value=\"0.5\"/></background>"),
        std::string("<bsdf type=\"mirror\" id=\"m\"/>"),
        std::string("<bsdf type=\"blinn_microfacet\" id=\"b\"/>"),
        std::string("<shape type=\"sphere\"><bsdf type=\"phong\"><rgb name=\"reflectance\" "
                    "value=\"0.5\"/></bsdf></shape>")}) {
    Scene torrey = scene_of(std::string(kPlastic) + "\n" + mark);
    ASSERT_TRUE(std::holds_alternative<PlasticBsdf>(model(torrey))) << mark;
    EXPECT_NE(joined(torrey).find("plastic read as torrey's (torrey's mark at "), std::string::npos)
        << joined(torrey);
    EXPECT_NE(joined(torrey).find("s.xml:4: "), std::string::npos) << joined(torrey);
  }
  // torrey's own name for the base colour marks it too.
  EXPECT_TRUE(std::holds_alternative<PlasticBsdf>(model(scene_of(
      R"(<bsdf type="plastic" id="p"><rgb name="reflectance" value="0.3"/></bsdf>)"))));
}

TEST_F(LegacyDialectTest, TheOptionOverridesTheRuleAndChangesTheHashOnlyThen) {
  const std::string marked =
      std::string(kPlastic) + "\n<background><rgb name=\"radiance\" value=\"1\"/></background>";
  const Scene rule = scene_of(marked);
  const Scene same = scene_of(marked, LegacyDialect::Torrey);
  const Scene other = scene_of(marked, LegacyDialect::Mitsuba);
  EXPECT_TRUE(std::holds_alternative<PlasticBsdf>(model(same)));
  EXPECT_TRUE(std::holds_alternative<MitsubaPlasticBsdf>(model(other)));
  EXPECT_NE(joined(other).find("plastic read as Mitsuba 0.6's (--dialect)"), std::string::npos)
      << joined(other);
  EXPECT_EQ(rule.hash, same.hash);
  EXPECT_NE(rule.hash, other.hash);
  EXPECT_TRUE(std::holds_alternative<PlasticBsdf>(model(scene_of(kPlastic, LegacyDialect::Torrey))));
  // Mitsuba 3 files are Mitsuba 3's whatever the option, without a word about dialects.
  const Scene m3 = scene_of(R"(<bsdf type="plastic" id="p"/>)", LegacyDialect::Torrey, "3.0.0");
  EXPECT_TRUE(std::holds_alternative<MitsubaPlasticBsdf>(model(m3)));
  EXPECT_EQ(joined(m3).find("dialect"), std::string::npos) << joined(m3);
}

TEST_F(LegacyDialectTest, PhongIsMitsuba06sDiffusePlusSpecularOrTorreysSingleLobe) {
  Scene mitsuba = scene_of(R"(<bsdf type="phong" id="p"/>)");
  const auto* m = std::get_if<MitsubaPhongBsdf>(&model(mitsuba));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(std::get<ConstantTexture>(m->diffuse).value, Color(0.5f));  // Mitsuba 0.6's defaults
  EXPECT_EQ(std::get<ConstantTexture>(m->specular).value, Color(0.2f));
  EXPECT_EQ(m->exponent, 30);
  EXPECT_NEAR(m->specular_sampling_weight, 0.2 / 0.7, 1e-6);
  // Reflectances that sum past 1 are scaled down as Mitsuba 0.6 does, with a warning.
  Scene bright = scene_of(R"(<bsdf type="phong" id="p"><rgb name="diffuseReflectance" value="0.9"/>
    <rgb name="specularReflectance" value="0.6"/></bsdf>)");
  const auto& b = std::get<MitsubaPhongBsdf>(model(bright));
  EXPECT_NEAR(std::get<ConstantTexture>(b.diffuse).value.x, 0.6, 1e-6);
  EXPECT_NEAR(std::get<ConstantTexture>(b.specular).value.x, 0.4, 1e-6);
  EXPECT_NE(joined(bright).find("both scaled by 1/1.5"), std::string::npos) << joined(bright);
  Scene torrey = scene_of(R"(<bsdf type="phong" id="p"><rgb name="reflectance" value="0.5"/></bsdf>)");
  EXPECT_TRUE(std::holds_alternative<PhongBsdf>(model(torrey)));
}

TEST_F(LegacyDialectTest, Mitsubas06PlasticConservesEnergyInAFurnace) {
  // A white linear Mitsuba plastic (diffuse 1, IOR 1.9) in a uniform background of 1 reflects
  // exactly 1: its internal scattering returns what the coat lets in. torrey's model has none
  // and loses some of it: the two dialects render the same file differently.
  const std::string body = R"(
  <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
  <shape type="sphere"><bsdf type="plastic"><float name="intIOR" value="1.9"/>
    <rgb name="diffuseReflectance" value="1"/></bsdf></shape>)";
  write_text(path("s.xml"), scene_xml(9, 9, "0,0,-4", "0,0,0", "0,1,0", 40, body));
  RenderSettings settings;
  settings.spp = 1024;
  settings.crop = Window{4, 4, 1, 1};
  const ChannelStats mitsuba =
      channel_stats(render_scene(load_scene(path("s.xml")), settings).image, 0);
  EXPECT_NEAR(mitsuba.mean, 1, 4 * mitsuba.standard_error + 1e-5);
  const ChannelStats torrey = channel_stats(
      render_scene(load_scene(path("s.xml"), {}, {}, LegacyDialect::Torrey), settings).image, 0);
  EXPECT_LT(torrey.mean, 1 - 8 * torrey.standard_error);
}

}  // namespace
}  // namespace darkroom::testing
